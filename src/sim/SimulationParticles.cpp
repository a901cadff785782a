// The particle side of Simulation: the DEM step written out in order, the neighbour build with
// migration and ghosts, bonding, diagnostics, health and bond checks, and the particle and bond
// tables of the snapshots and of a prepared bed.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "lbdem/core/Log.hpp"
#include "lbdem/decomposition/Reduction.hpp"
#include "lbdem/sim/Simulation.hpp"

#include "SeriesColumns.hpp"

namespace lbdem {

using dem::Motion;
using dem::Pair;

namespace {
std::uint64_t keyHash(std::int64_t lo, std::int64_t hi) {
    std::uint64_t h = static_cast<std::uint64_t>(lo) * 0x9E3779B97F4A7C15ULL ^
                      static_cast<std::uint64_t>(hi) * 0xC2B2AE3D27D4EB4FULL;
    return h ^ (h >> 29);
}
} // namespace

// One DEM step (velocity Verlet, kick-drift-kick):
//  1. half kick and drift of the owned particles;
//  2. neighbour build (migrate, borders, pair list, reaction slots) if some particle moved more
//     than skin/2 since the last one, otherwise forward the ghosts' positions and velocities;
//  3. pair forces on the owned pairs; 4. reactions to the ranks owning the ghosts;
//  5. per-particle sums in partner-id order, walls, gravity; 6. half kick, erosion flags.
void Simulation::advanceParticles(double time) {
    dem::ParticleSystem& p = *particles_;
    const double dt = dem_.dt;
    StageClock clock(timers_, Stage::DemIntegrate);
    p.kickDrift(dt);
    clock.to(Stage::DemComm);
    const double moved = ranks_ > 1 ? globalMax(comm_, p.maxDisplacementSq()) : p.maxDisplacementSq();
    // a particle gone non-finite or further than the ghost range in one go: stop here, on every rank
    if (!(moved <= dem_.ghostRange * dem_.ghostRange)) checkParticles();
    if (!(moved <= 0.25 * dem_.skin * dem_.skin))
        neighbourBuild();
    else
        exchange_->forward(p);
    clock.to(Stage::DemPairs);
    p.computePairForces(time + dt);
    clock.to(Stage::DemComm);
    exchange_->reverse(p);
    clock.to(Stage::DemIntegrate);
    p.sumForces();
    p.kick(dt);
}

void Simulation::neighbourBuild() {
    dem::ParticleSystem& p = *particles_;
    exchange_->forward(p); // ghosts' current positions decide where pair records go
    exchange_->migrate(p);
    exchange_->borders(p);
    p.buildPairs();
    exchange_->announceReactions(p);
    ++counters_.neighbourBuilds;
}

void Simulation::initialiseParticles() {
    dem::ParticleSystem& p = *particles_;
    counters_.particles = static_cast<long>(dem_.particles.size());
    counters_.particleMass = 0.0;
    for (const auto& s : dem_.particles) {
        counters_.particleMass += dem_.density * std::numbers::pi * s.r * s.r;
        if (exchange_->ownerOf(s.x, s.y) == rank_) p.store().addOwned(s);
    }
    exchange_->borders(p);
    p.buildPairs();
    exchange_->announceReactions(p);
    if (dem_.laws.bonds()) {
        const auto keys = exchange_->allKeys(p.bondCandidates());
        p.createBonds(keys);
        counters_.bonds = static_cast<long>(keys.size());
        counters_.bondChecksum = 0;
        for (const auto& k : keys) counters_.bondChecksum += keyHash(k.first, k.second);
    }
    p.computePairForces(0.0);
    exchange_->reverse(p);
    p.sumForces();
    checkBonds();
}

Simulation::ParticleDiagnostics Simulation::particleDiagnostics() {
    const dem::ParticleStore& s = particles_->store();
    const int n = s.owned();
    std::vector<std::int64_t> ids(s.id.begin(), s.id.begin() + n);
    std::vector<std::vector<double>> v(2, std::vector<double>(static_cast<std::size_t>(n)));
    long eroded = 0;
    for (int i = 0; i < n; ++i) {
        v[0][static_cast<std::size_t>(i)] = s.kineticEnergy(i);
        v[1][static_cast<std::size_t>(i)] = s.eroded[i] ? s.m[i] : 0.0;
        eroded += s.eroded[i];
    }
    const auto sums = idOrderedSums(comm_, ids, v, counters_.particles);
    ParticleDiagnostics d;
    d.kinetic = sums[0];
    d.erodedMassFraction = sums[1] / counters_.particleMass;
    d.eroded = globalSumLong(comm_, eroded);
    d.intactBonds = globalSumLong(comm_, particles_->intactBonds());
    d.brokenBonds = globalSumLong(comm_, static_cast<long>(particles_->brokenBonds().size()));
    d.maxOverlap = globalMax(comm_, particles_->maxRelativeOverlap());
    return d;
}

std::vector<double> Simulation::trackedState() {
    const int per =
        static_cast<int>(series::kTracked.size() + (setup_.fluid ? series::kTrackedFluid.size() : 0));
    std::vector<double> local(dem_.track.size() * static_cast<std::size_t>(per), 0.0);
    if (local.empty()) return local;
    const dem::ParticleStore& s = particles_->store();
    for (int i = 0; i < s.owned(); ++i)
        for (std::size_t k = 0; k < dem_.track.size(); ++k) {
            if (s.id[i] != dem_.track[k]) continue;
            double* v = local.data() + k * static_cast<std::size_t>(per);
            // series::kTracked, then series::kTrackedFluid
            const double q[series::kTracked.size() + series::kTrackedFluid.size()] = {
                s.x[i],  s.y[i], s.vx[i], s.vy[i], s.w[i], s.fx[i],
                s.fy[i], s.t[i], s.hx[i], s.hy[i], s.ht[i]};
            std::copy(q, q + per, v);
        }
    // one rank holds each value, the others add zeros: exact
    mpi_.sum(local);
    return local;
}

void Simulation::checkBonds() {
    if (!dem_.laws.bonds()) return;
    const dem::ParticleSystem& p = *particles_;
    long records = 0;
    std::uint64_t sum = 0;
    for (const Pair& q : p.pairs())
        if (q.bonded) {
            ++records;
            sum += keyHash(q.lo, q.hi);
        }
    for (const auto& b : p.brokenBonds()) {
        ++records;
        sum += keyHash(b.lo, b.hi);
    }
    std::uint64_t all[2] = {static_cast<std::uint64_t>(records), sum};
    mpi_.sum(all, 2);
    if (static_cast<long>(all[0]) != counters_.bonds || all[1] != counters_.bondChecksum)
        throw std::logic_error(
            log::cat("bond bookkeeping broken at step ", counters_.step, ": ", all[0],
                     " bonds held (intact + broken) over all ranks instead of ", counters_.bonds,
                     all[1] != counters_.bondChecksum ? ", and the set of bond keys changed" : ""));
}

int Simulation::findBadParticle() const {
    const dem::ParticleStore& s = particles_->store();
    const double margin =
        config_.coupling.periodicParticles ? -dem_.ghostRange : 0.0; // periodic x: stay clear of the wrap
    for (int i = 0; i < s.owned(); ++i)
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !std::isfinite(s.vx[i]) ||
            !std::isfinite(s.vy[i]) || !std::isfinite(s.w[i]) || s.x[i] < -s.r[i] - margin ||
            s.x[i] > setup_.length + s.r[i] + margin || s.y[i] < -s.r[i] || s.y[i] > setup_.height + s.r[i])
            return i;
    return -1;
}

void Simulation::checkParticles() {
    const dem::ParticleStore& s = particles_->store();
    const int bad = findBadParticle();
    const int where = firstRankWhere(comm_, bad >= 0);
    if (where < 0) return;
    std::ostringstream m;
    if (bad >= 0)
        m << "the particles went unstable at step " << counters_.step << " (t = " << time()
          << " s): particle " << s.id[bad] << " on rank " << rank_ << " at (" << s.x[bad] << ", " << s.y[bad]
          << ") m with velocity (" << s.vx[bad] << ", " << s.vy[bad]
          << ") m/s is non-finite or outside the domain [0, " << setup_.length << "] x [0, " << setup_.height
          << "] m"
          << (config_.coupling.periodicParticles
                  ? " (with periodic x, particles must stay a ghost range away from x = 0 and x = L)"
                  : "")
          << watchdog_.causes(false) << "; the last snapshot written before this step is intact";
    throw UnstableRun(broadcastText(comm_, where, m.str()));
}

} // namespace lbdem
