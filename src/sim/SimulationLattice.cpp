// The decomposition and the lattice's steps. Every scene runs on the blocks of a BlockLayout:
// strips (decomposition.kind = "strips", the default: one full-height block per rank, cut by the
// StripLayout) or METIS blocks ("metis"). LatticeBlocks holds this rank's blocks, each a FluidLattice
// frame with its own boundary links, and their halo; the fluid step is LatticeBlocks::step. A
// coupled scene gives each block its own SolidCoupling (its map covers the block's ghost cells),
// a halo of all nine populations, and after the refills a BlockRefill; the loads are summed in
// global column and row order (ParticleExchange::reduceHydro), the mass in column order
// (blockColumnSums). The results are the same bits on any decomposition and rank count: the same
// kernel and rules on the same global ghost values. Checkpoints hold the global populations, so a
// run continues on blocks or on strips alike. A particle-only scene needs no lattice: only its
// ParticleExchange sees the blocks (laid over the particle domain in cells of domain.dx).
#include <algorithm>
#include <cmath>

#include "lbdem/core/Log.hpp"
#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/decomposition/Reduction.hpp"
#include "lbdem/sim/Simulation.hpp"

namespace lbdem {

namespace {

// decomposition.block = 0: about eight blocks a rank, in multiples of 16 cells from 32 to 256.
// Every block pays for its four halo sides and its own solid-map lists, so small blocks are dear
// (the full JET scene eroding at -np 2, docs/scaling.md: 30.9 lattice steps/s on blocks of 32,
// 57.3 on 64, 86.8 on 128, 86.9 on 256); eight a rank leave METIS room to balance. The results
// are those of any other block size, bit for bit.
int defaultBlock(int nx, int ny, int ranks) {
    const double cells = static_cast<double>(nx) * static_cast<double>(ny);
    int b = static_cast<int>(std::sqrt(cells / (8.0 * ranks))) / 16 * 16;
    b = std::clamp(b, 32, 256);
    auto blocks = [&](int s) {
        return static_cast<long>((nx + s - 1) / s) * static_cast<long>((ny + s - 1) / s);
    };
    while (b > 32 && blocks(b) < 8L * ranks) b -= 16;
    return b;
}

} // namespace

// The one place that asks decomposition.kind: it makes the partitioner, and everything after goes
// through it (Partitioner.hpp) and the layout it makes.
void Simulation::buildDecomposition(const Scene& scene) {
    DecompositionSetup& d = config_.decomposition;
    const bool periodicX = setup_.fluid && setup_.boundaries.periodicX();
    try {
        if (d.kind == "metis") {
            if (d.block == 0) d.block = defaultBlock(setup_.nx, setup_.ny, ranks_);
            partitioner_ = metisPartitioner(setup_.nx, setup_.ny, d.block, ranks_, periodicX,
                                            setup_.boundaries.periodicY(), d.grainCost);
        } else {
            // coupled: two edge columns on each side (late link fills), so at least four per strip;
            // strips balanced on measured weights (a rebalance) stay as wide as the particles' ghost range
            partitioner_ =
                stripPartitioner(setup_.nx, setup_.ny, ranks_, periodicX, config_.coupled ? 4 : 2,
                                 dem_.enabled ? static_cast<int>(std::ceil(dem_.ghostRange / setup_.dx)) : 0);
        }
        std::vector<std::pair<double, double>> grains; // coupled: the initial grain centres, in cells
        if (config_.coupled)
            for (const dem::ParticleSpec& p : dem_.particles)
                grains.push_back({p.x / setup_.dx, p.y / setup_.dx});
        // a rebalance: the costs measured so far, and the ranks' shares
        const std::vector<double> weights =
            options_.unitWeights.empty() ? partitioner_->initialWeights(grains) : options_.unitWeights;
        blockLayout_ = std::make_unique<BlockLayout>(
            partitioner_->layout(partitioner_->owners(weights, options_.rankShares)));
    } catch (const std::invalid_argument& e) {
        if (d.kind == "metis")
            scene["decomposition"].fail("block",
                                        std::string(e.what()) + ": use a smaller block or fewer ranks");
        throw SceneError(scene.name() + ": " + e.what());
    }
}

void Simulation::buildLattice() {
    lattice_ = std::make_unique<LatticeBlocks<D2Q9>>(
        comm_, *blockLayout_, setup_.collision, setup_.boundaries, config_.coupled,
        config_.coupled ? coupling::SolidCoupling::kEdgeWidth : 1, setup_.stores);
    if (!config_.coupled) return;
    // a particle moves less than the skin between two neighbour builds (the layouts)
    const double margin = dem_.skin / setup_.dx + 2.0;
    for (std::size_t k = 0; k < lattice_->size(); ++k) {
        FluidLattice<D2Q9>& b = (*lattice_)[k];
        blockCouplings_.push_back(std::make_unique<coupling::SolidCoupling>(
            b.frame(), config_.coupling.hydraulicRatio, setup_.units(), config_.coupling.remapTolerance,
            setup_.ny, margin));
        for (const auto& r : config_.coupling.rings) blockCouplings_.back()->addRing(r[0], r[1], r[2]);
        if (config_.coupling.refill == "equilibrium")
            blockCouplings_.back()->setRefill(coupling::SolidCoupling::Refill::Equilibrium);
        b.setSolidMask(&blockCouplings_.back()->solid());
        blockCouplings_.back()->setWatchedCells(b.boundaryWholeCellReads());
    }
    // the next step's fills during this step's kernel need frames of whole columns (one row of
    // blocks: strips, or METIS blocks as tall as the lattice): planAhead keeps a fill away from the
    // two side edges, whose ghosts the next step's halo brings, but a frame with ghost rows above or
    // below would need that of its top and bottom rows too, in every column, and the links of a
    // partial split across blocks (SolidCoupling's split partials) are summed by the reduction in
    // an order the fills ahead would have to keep across frames
    aheadAllowed_ = config_.coupling.fillAhead && blockLayout_->blocksY() == 1;
    blockRefill_ = std::make_unique<BlockRefill>(comm_, *blockLayout_);
}

// The coupled step, in order (STYLE "the step, in one place"):
//  1. map the particles onto each block: solid cells, refills scheduled, links (unless the last
//     step made this map ahead, see below);
//  2. start the halo (all nine populations); domain boundaries; on a strip whose neighbours are
//     other ranks, the refills and link fills that need no halo data and the interior columns;
//  3. finish the halo; the other refills, and the refilled cells that other blocks hold as ghosts
//     (BlockRefill); the other link fills and columns, each block of columns just after the link
//     fills that start in it (their populations are then in cache); swap (cells inside particles
//     hold passive "internal fluid": never read by the fluid, left out of the diagnostics, shown
//     with the particle's velocity in the output);
//  4. reduce the per-column partial forces to the particles' owners (global column and row order);
//  5. n_sub DEM sub-steps with that load held (each with its ghost update and reactions), then
//     the ghosts' full-step velocities for the next map.
// Every value a block reads is the one it reads on any other decomposition (the boundary rules read
// the cells before their refill everywhere).
//
// Ahead (`ahead`: no one reads the state between this step and the next; coupling.fill_ahead, on
// strips): a link fill reads populations the kernel wrote a whole sweep
// before, which have left the core's caches, and costs several times what it costs with them hot
// (docs/performance.md). So the kernel waits: steps 2-3 do the fills alone, then 4 and 5, then the
// next step's map, then the kernel sweeps the columns and fills the next step's links of column
// x - 1 as soon as it has written column x (SolidCoupling::planAhead: the columns whose fill has
// then the inputs it would have after the next step's halo, boundaries and refills). The next step
// skips its map and those fills. The same arithmetic in the same order: the same bits.
void Simulation::advanceCoupled(bool ahead) {
    dem::ParticleStore& store = particles_->store();
    LatticeBlocks<D2Q9>& lattice = *lattice_;
    const std::vector<PopulationField<D2Q9>*>& f = lattice.current();
    const std::size_t n = lattice.size();
    ahead = ahead && aheadAllowed_;
    // a strip between other ranks' strips does its inner work while the halo travels
    auto early = [&](std::size_t k) {
        const BlockFrame& fr = lattice[k].frame();
        return lattice.overlap(k) == HaloOverlap::Sides && !fr.haloBelow && !fr.haloAbove;
    };
    StageClock clock(timers_, Stage::SolidMap);
    // link fills and kernel interleaved by blocks of kColumns columns [x0, x1) of block k; ahead,
    // the fills alone
    constexpr int kColumns = 2;
    auto fillAndUpdate = [&](std::size_t k, int x0, int x1) {
        coupling::SolidCoupling& c = *blockCouplings_[k];
        FluidLattice<D2Q9>& b = lattice[k];
        clock.to(Stage::Links);
        if (ahead) {
            c.fillColumns(*f[k], x0, x1);
            return;
        }
        for (int a = x0; a < x1; a += kColumns) {
            const int e = std::min(a + kColumns, x1);
            clock.to(Stage::Links);
            c.fillColumns(*f[k], a, e);
            clock.to(Stage::Interior);
            b.updateColumns(a, e);
        }
    };

    if (!aheadPending_)
        for (std::size_t k = 0; k < n; ++k)
            blockCouplings_[k]->remap(store, *f[k], counters_.neighbourBuilds);
    clock.to(Stage::Boundaries);
    lattice.halo().start(f);
    for (std::size_t k = 0; k < n; ++k) lattice[k].fillLocalGhosts(counters_.step);
    for (std::size_t k = 0; k < n; ++k)
        if (early(k)) {
            clock.to(Stage::Links);
            blockCouplings_[k]->applyEarlyRefills(*f[k]);
            const int w = lattice[k].edgeWidth();
            fillAndUpdate(k, w, lattice[k].frame().nx - w);
        }
    clock.to(Stage::HaloWait);
    lattice.halo().finish(f);
    for (std::size_t k = 0; k < n; ++k) lattice[k].fillAfterHalo();
    clock.to(Stage::Links);
    refillEdge_.resize(n);
    refillGhost_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        coupling::SolidCoupling& c = *blockCouplings_[k];
        if (!early(k)) c.applyEarlyRefills(*f[k]);
        c.applyLateRefills(*f[k]);
        refillEdge_[k] = &c.refilledEdgeCells();
        refillGhost_[k] = &c.refilledGhostCells();
    }
    blockRefill_->exchange(f, refillEdge_, refillGhost_);
    for (std::size_t k = 0; k < n; ++k)
        if (early(k)) blockCouplings_[k]->applyLateLinks(*f[k]);
    for (std::size_t k = 0; k < n; ++k)
        if (!early(k))
            fillAndUpdate(k, 0, lattice[k].frame().nx);
        else if (!ahead) {
            clock.to(Stage::Interior);
            lattice[k].updateEdges();
        }
    if (!ahead) lattice.swap();
    clock.to(Stage::ForceReduce);
    blockLoads_.clear();
    for (const auto& c : blockCouplings_)
        blockLoads_.push_back(
            {&c->forces(), &c->split(), &c->splitFirst(), &c->splitCount(), &c->linkLoads(), c->frame().y0});
    const UnitConverter u = setup_.units();
    exchange_->reduceHydro(*particles_, blockLoads_, u.forceToSI(1.0), u.forceToSI(1.0) * setup_.dx);
    clock.pause(); // the sub-steps time their own stages
    const double t = time();
    for (long k = 0; k < config_.time.substeps; ++k) advanceParticles(t + static_cast<double>(k) * dem_.dt);
    // ghosts carry half-step velocities after a DEM step; the lattice needs the full-step ones
    clock.to(Stage::DemComm);
    exchange_->forward(*particles_);
    aheadPending_ = ahead;
    if (ahead) {
        // the next step's map, then the kernel with the next step's fills one column behind it
        clock.to(Stage::SolidMap);
        for (std::size_t k = 0; k < n; ++k) {
            blockCouplings_[k]->remapAhead(store, counters_.neighbourBuilds);
            blockCouplings_[k]->planAhead();
        }
        for (std::size_t k = 0; k < n; ++k) {
            coupling::SolidCoupling& c = *blockCouplings_[k];
            FluidLattice<D2Q9>& b = lattice[k];
            PopulationField<D2Q9>& next = b.next();
            const int nx = b.frame().nx;
            clock.to(Stage::Interior);
            for (int x = 0; x < nx; ++x) {
                b.updateColumns(x, x + 1);
                if (x == 0 || !c.aheadAt(x - 1)) continue;
                clock.to(Stage::Links);
                c.fillAhead(next, x - 1);
                clock.to(Stage::Interior);
            }
        }
        lattice.swap();
        const std::vector<PopulationField<D2Q9>*>& written = lattice.current();
        for (std::size_t k = 0; k < n; ++k) blockCouplings_[k]->bookCovered(*written[k]);
    }
    ++counters_.step;
}

void Simulation::couplingMass(double& covered, double& refilled) {
    covered = refilled = 0.0;
    const int nx = setup_.nx;
    const std::vector<double> sums =
        blockColumnSums(comm_, *blockLayout_, 2, [&](std::size_t k, double* s, int stride) {
            blockCouplings_[k]->continueMassColumns(s, s + stride);
        });
    for (int x = 0; x < nx; ++x) {
        covered += sums[static_cast<std::size_t>(x)];
        refilled += sums[static_cast<std::size_t>(nx + x)];
    }
}

double Simulation::localMaxSpeed(int& gx, int& gy) const {
    gx = gy = 0;
    return lattice_ ? lattice_->maxSpeed(gx, gy) : 0.0;
}

bool Simulation::localFinite() const {
    return !lattice_ || lattice_->allFinite();
}

std::size_t Simulation::fluidBytes() const {
    return lattice_ ? lattice_->bytes() : 0;
}

double Simulation::localCells() const {
    double n = 0.0;
    for (int id : blockLayout_->owned(rank_)) {
        const BlockFrame f = blockLayout_->frame(id);
        n += static_cast<double>(f.nx) * f.ny;
    }
    return n;
}

std::string Simulation::decompositionSummary() const {
    double total = 0.0;
    std::string per;
    for (std::size_t r = 0; r < haloBytes_.size(); ++r) {
        total += haloBytes_[r];
        per += log::cat(r ? " " : "", haloBytes_[r]);
    }
    const std::string halo =
        haloBytes_.empty() ? "" : log::cat(", halo ", total, " bytes per step (by rank: ", per, ")");
    return "  decomposition  " + partitioner_->describe(*blockLayout_) + halo + "\n";
}

} // namespace lbdem
