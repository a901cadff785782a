// The watchdog: every watchdog.every_steps steps one small reduction over the state, so a run
// that goes wrong stops at once with where and when, instead of writing nonsense for hours.
//   fluid      non-finite populations, local Mach number above watchdog.max_mach (default 0.7: past
//              it the D2Q9 equilibrium carries compressibility errors of order Ma^2 ~ 50 %)
//   particles  non-finite or outside the domain, pair overlap above watchdog.max_overlap x the
//              smaller radius
//   mass       at the series rows, in closed domains (inlets and outlets change the mass by right):
//              relative drift of the fluid mass (with the covered and refilled mass booked in
//              coupled runs) above watchdog.max_mass_drift
// On a trip: UnstableRun (exit code 3) naming the rank, the position, the step, the quantity and
// its value; run() then writes snapshot_STEP_unstable.h5 beside the last good snapshot.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "lbdem/core/Log.hpp"
#include "lbdem/decomposition/Reduction.hpp"
#include "lbdem/sim/Simulation.hpp"

namespace lbdem {

void Simulation::refuseInitialOverlaps(const Scene& scene) const {
    const auto& g = dem_.particles;
    if (g.size() < 2) return;
    // linked cells of the largest diameter: each grain against its own and the next cells
    const double cell = 2.0 * dem_.rmax;
    double xlo = g[0].x, ylo = g[0].y;
    for (const auto& p : g) {
        xlo = std::min(xlo, p.x);
        ylo = std::min(ylo, p.y);
    }
    std::map<std::pair<long, long>, std::vector<std::size_t>> cells;
    for (std::size_t k = 0; k < g.size(); ++k)
        cells[{static_cast<long>((g[k].x - xlo) / cell), static_cast<long>((g[k].y - ylo) / cell)}].push_back(
            k);
    double worst = 0.0;
    std::size_t wi = 0, wj = 0;
    for (const auto& [key, items] : cells)
        for (long ax = key.first - 1; ax <= key.first + 1; ++ax)
            for (long ay = key.second - 1; ay <= key.second + 1; ++ay) {
                const auto it = cells.find({ax, ay});
                if (it == cells.end()) continue;
                for (std::size_t i : items)
                    for (std::size_t j : it->second) {
                        if (j <= i) continue;
                        const double d = std::hypot(g[j].x - g[i].x, g[j].y - g[i].y);
                        const double o = (g[i].r + g[j].r - d) / std::min(g[i].r, g[j].r);
                        if (o > worst) {
                            worst = o;
                            wi = i;
                            wj = j;
                        }
                    }
            }
    if (worst <= config_.watchdog.maxOverlap) return;
    throw SceneError(log::cat(scene.name(), ": particles.source = \"", dem_.source, "\": grains ", g[wi].id,
                              " at (", g[wi].x, ", ", g[wi].y, ") m and ", g[wj].id, " at (", g[wj].x, ", ",
                              g[wj].y, ") m overlap by ", worst,
                              " of the smaller radius before the first step, above "
                              "watchdog.max_overlap = ",
                              config_.watchdog.maxOverlap,
                              " (a settled bed overlaps by a few percent; "
                              "such a spring would throw the grains apart)"));
}

std::string Simulation::unstableCauses(bool fluid) const {
    // the scene keys that set the quantity that tripped, with their values: where no physical
    // range can be stated up front, these are the ones to look at
    std::ostringstream c;
    c << std::setprecision(6) << "; the keys that set it: ";
    if (fluid) {
        c << "fluid.tau = " << setup_.tau << " (" << setup_.dtFrom
          << ", fluid.viscosity = " << setup_.viscosity << " m^2/s), the largest boundary or initial speed "
          << setup_.maxBoundarySpeed << " m/s = Mach " << setup_.mach
          << " (boundary.*.velocity, fluid.initial_velocity, against fluid.lattice_speed), fluid.body_force "
             "= ["
          << setup_.collision.gx * setup_.dx / (setup_.dt * setup_.dt) << ", "
          << setup_.collision.gy * setup_.dx / (setup_.dt * setup_.dt) << "] m/s^2, fluid.collision";
    } else {
        double vmax = 0.0, wmax = 0.0;
        for (const auto& p : dem_.particles) {
            vmax = std::max(vmax, std::hypot(p.vx, p.vy));
            wmax = std::max(wmax, std::abs(p.w) * p.r);
        }
        c << "contact.kn = " << dem_.laws.kn << " N/m (k_max " << dem_.kMax << " from " << dem_.kMaxFrom
          << "), the DEM step " << dem_.dt << " s = " << dem_.dt / dem_.dtCritical
          << " dt_crit (dem.dt, dem.dt_fraction, coupling.substeps), the fastest given grain " << vmax
          << " m/s and rim speed " << wmax
          << " m/s (particles.grain.*.velocity and omega, or particles.file), "
          << "particles.gravity = [" << dem_.gravity[0] << ", " << dem_.gravity[1] << "] m/s^2";
        if (config_.coupled)
            c << ", and the fluid's load (" << setup_.maxBoundarySpeed << " m/s at the boundaries)";
    }
    return c.str();
}

void Simulation::checkWatchdog() {
    ScopedStage timer(timers_, Stage::Diagnostics);
    Comm::ValueRank all[3] = {{0.0, rank_}, {0.0, rank_}, {0.0, rank_}};
    Comm::ValueRank* local = all; // reduced in place
    int fx = 0, fy = 0, pair = -1;
    double mach = 0.0;
    if (setup_.fluid) {
        mach = localMaxSpeed(fx, fy) * std::sqrt(3.0);
        local[0].value = std::isfinite(mach) ? mach : std::numeric_limits<double>::max();
    }
    if (particles_) {
        local[1].value = findBadParticle() >= 0 ? 1.0 : 0.0;
        const double o = particles_->maxRelativeOverlap(&pair);
        local[2].value = std::isfinite(o) ? o : std::numeric_limits<double>::max();
    }
    mpi_.maxLoc(all, 3);
    if (all[1].value > 0.0) checkParticles(); // throws, with the particle
    const UnitConverter u = setup_.units();
    std::ostringstream m;
    int where = -1;
    if (all[0].value > config_.watchdog.maxMach) {
        where = all[0].rank;
        if (rank_ == where) {
            const double x = (fx + 0.5) * setup_.dx, y = (fy + 0.5) * setup_.dx;
            m << "watchdog: the fluid went unstable at step " << step_ << " (t = " << time() << " s) on rank "
              << rank_ << ": ";
            if (!std::isfinite(mach))
                m << "non-finite populations in cell (" << fx << ", " << fy << ")";
            else
                m << "local Mach number " << mach << " (speed " << u.velocityToSI(mach / std::sqrt(3.0))
                  << " m/s) in cell (" << fx << ", " << fy << ")";
            m << " at (" << x << ", " << y << ") m, above watchdog.max_mach = " << config_.watchdog.maxMach
              << unstableCauses(true);
        }
    } else if (all[2].value > config_.watchdog.maxOverlap) {
        where = all[2].rank;
        if (rank_ == where) {
            const dem::ParticleStore& s = particles_->store();
            const dem::Pair& q = particles_->pairs()[static_cast<std::size_t>(pair)];
            m << "watchdog: the particles went unstable at step " << step_ << " (t = " << time()
              << " s) on rank " << rank_ << ": particles " << q.lo << " at (" << s.x[q.a] << ", " << s.y[q.a]
              << ") m and " << q.hi << " at (" << s.x[q.b] << ", " << s.y[q.b] << ") m overlap by "
              << local[2].value
              << " of the smaller radius, above watchdog.max_overlap = " << config_.watchdog.maxOverlap
              << " (contact stiffness too low for the load, or a DEM step too long)" << unstableCauses(false);
        }
    }
    if (where < 0) return;
    m << "; the last snapshot written before this step is intact";
    throw UnstableRun(broadcastText(comm_, where, m.str()));
}

void Simulation::checkMassDrift(double drift, const char* what) {
    if (!config_.watchdog.closedDomain ||
        (!(std::abs(drift) > config_.watchdog.maxMassDrift) && std::isfinite(drift)))
        return;
    std::ostringstream m;
    m << "watchdog: the fluid mass went wrong at step " << step_ << " (t = " << time() << " s): " << what
      << " = " << drift << ", above watchdog.max_mass_drift = " << config_.watchdog.maxMassDrift
      << "; the last snapshot written before this step is intact";
    throw UnstableRun(m.str());
}

} // namespace lbdem
