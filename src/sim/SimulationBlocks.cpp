// A Simulation on METIS blocks (decomposition.kind = "metis"). Each rank runs the
// blocks BlockLayout gives it, every one a FluidLattice frame with its own boundary links; the
// BlockHalo fills their ghosts from neighbour blocks, here or on other ranks. The results are
// those of strips bit for bit: the same kernel and rules on the same global ghost values, the mass
// summed in the strips' order (blockColumnMass), the fields written to the same global datasets.
// Checkpoints hold the global populations, so a run continues on blocks or on strips alike. A
// particle-only scene on blocks needs no lattice: only its ParticleExchange sees the blocks (laid
// over the particle domain in cells of domain.dx, as its strips are). A coupled scene gives each
// block its own SolidCoupling (its map covers the block's ghost cells), a halo of all nine
// populations, and after the refills a BlockRefill; the loads are summed as strips sum them
// (ParticleExchange::reduceHydroBlocks). Not on blocks: load balance (refused with exit code 2).
#include <algorithm>
#include <cmath>

#include "decomposition/Reduction.hpp"
#include "lbdem/core/Log.hpp"
#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/sim/Simulation.hpp"

namespace lbdem {

void Simulation::readDecompositionSetup(const Scene& scene) {
    const SceneTable d = scene["decomposition"];
    const std::string kind = d.choice("kind", "strips", {"strips", "metis"});
    block_ = static_cast<int>(d.integer("block", 32, Range::closed(2, 1 << 20)));
    // a grain's work per lattice step (its map, links and DEM sub-steps) in cell updates: about 450
    // in the small jet scene here (docs/scaling.md); blocks are weighted by cells and grains
    const double grainCost = d.number("grain_cost", 400.0, Range::closed(0.0, 1e7));
    if (kind != "metis") return;
    try {
        std::vector<std::pair<double, double>> grains; // coupled: the initial grain centres, in cells
        if (coupled_)
            for (const dem::ParticleSpec& p : dem_.particles)
                grains.push_back({p.x / setup_.dx, p.y / setup_.dx});
        if (!options_.blockWeights.empty()) // a rebalance: the costs measured so far
            blockLayout_ = std::make_unique<BlockLayout>(
                setup_.nx, setup_.ny, block_, ranks_, setup_.boundaries.periodicX(),
                setup_.boundaries.periodicY(), options_.blockWeights, options_.rankShares);
        else
            blockLayout_ = std::make_unique<BlockLayout>(setup_.nx, setup_.ny, block_, ranks_,
                                                         setup_.boundaries.periodicX(),
                                                         setup_.boundaries.periodicY(), grains, grainCost);
    } catch (const std::invalid_argument& e) {
        d.fail("block", std::string(e.what()) + ": use a smaller block or fewer ranks");
    }
}

void Simulation::buildBlocks() {
    for (int id : blockLayout_->owned(rank_)) {
        blocks_.push_back(
            std::make_unique<FluidLattice>(blockLayout_->frame(id), setup_.collision, setup_.boundaries));
        constBlocks_.push_back(blocks_.back().get());
        blockFields_.push_back(&blocks_.back()->current());
    }
    blockHalo_ = std::make_unique<BlockHalo>(comm_, *blockLayout_, blockFields_, coupled_);
    if (coupled_) {
        // a particle moves less than the skin between two neighbour builds (the layouts)
        const double margin = dem_.skin / setup_.dx + 2.0;
        for (auto& b : blocks_) {
            blockCouplings_.push_back(std::make_unique<coupling::SolidCoupling>(
                b->frame(), hydraulicRatio_, setup_.dx, setup_.dt, remapTolerance_, setup_.ny, margin));
            for (const auto& r : rings_) blockCouplings_.back()->addRing(r[0], r[1], r[2]);
            b->setSolidMask(&blockCouplings_.back()->solid());
        }
        blockRefill_ = std::make_unique<BlockRefill>(comm_, *blockLayout_);
    }
    // the output order: every row of every block, sorted by global row, then column
    for (std::size_t k = 0; k < blocks_.size(); ++k)
        for (int row = 0; row < blocks_[k]->frame().ny; ++row) rowRuns_.push_back({static_cast<int>(k), row});
    std::sort(rowRuns_.begin(), rowRuns_.end(), [&](const RowRun& a, const RowRun& b) {
        const StripFrame &fa = blocks_[static_cast<std::size_t>(a.block)]->frame(),
                         &fb = blocks_[static_cast<std::size_t>(b.block)]->frame();
        return fa.y0 + a.row != fb.y0 + b.row ? fa.y0 + a.row < fb.y0 + b.row : fa.x0 < fb.x0;
    });
}

// The fluid step on blocks: halo started (local copies done), domain boundaries of every block;
// the blocks whose ghosts all come from this rank are updated while the messages travel; then the
// halo finished, the other blocks updated; swap.
void Simulation::advanceBlocks() {
    for (std::size_t k = 0; k < blocks_.size(); ++k) blockFields_[k] = &blocks_[k]->current();
    const double t0 = wallSeconds();
    blockHalo_->start(blockFields_);
    for (auto& b : blocks_) b->fillLocalGhosts(step_);
    const double t1 = wallSeconds();
    timers_.add(Stage::Boundaries, t1 - t0);
    for (std::size_t k = 0; k < blocks_.size(); ++k)
        if (!blockHalo_->remote(k)) {
            blocks_[k]->fillAfterHalo();
            blocks_[k]->updateColumns(0, blocks_[k]->frame().nx);
        }
    const double t2 = wallSeconds();
    timers_.add(Stage::Interior, t2 - t1);
    blockHalo_->finish(blockFields_);
    const double t3 = wallSeconds();
    timers_.add(Stage::HaloWait, t3 - t2);
    for (std::size_t k = 0; k < blocks_.size(); ++k)
        if (blockHalo_->remote(k)) {
            blocks_[k]->fillAfterHalo();
            blocks_[k]->updateColumns(0, blocks_[k]->frame().nx);
        }
    for (auto& b : blocks_) b->swap();
    timers_.add(Stage::Edges, wallSeconds() - t3);
    ++step_;
}

// The coupled step on blocks, in the order of the strips' (advanceCoupled) but without overlap:
// map every block; the halo (all nine populations) and the domain boundaries; the refills, the
// refilled cells that other blocks hold as ghosts; the link fills; collide-stream; the loads summed
// as strips sum them; the DEM sub-steps. Every value a block reads is the one a strip reads at that
// point (the boundary rules read the cells before their refill on strips too).
void Simulation::advanceCoupledBlocks() {
    const dem::ParticleStore& store = particles_->store();
    const std::size_t n = blocks_.size();
    for (std::size_t k = 0; k < n; ++k) blockFields_[k] = &blocks_[k]->current();
    const double t0 = wallSeconds();
    for (std::size_t k = 0; k < n; ++k)
        blockCouplings_[k]->remap(store, blocks_[k]->current(), neighbourBuilds_);
    const double t1 = wallSeconds();
    timers_.add(Stage::SolidMap, t1 - t0);
    blockHalo_->start(blockFields_);
    for (auto& b : blocks_) b->fillLocalGhosts(step_);
    const double t2 = wallSeconds();
    timers_.add(Stage::Boundaries, t2 - t1);
    blockHalo_->finish(blockFields_);
    for (auto& b : blocks_) b->fillAfterHalo();
    const double t3 = wallSeconds();
    timers_.add(Stage::HaloWait, t3 - t2);
    refillEdge_.resize(n);
    refillGhost_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        coupling::SolidCoupling& c = *blockCouplings_[k];
        c.applyEarlyRefills(blocks_[k]->current());
        c.applyLateRefills(blocks_[k]->current());
        refillEdge_[k] = &c.refilledEdgeCells();
        refillGhost_[k] = &c.refilledGhostCells();
    }
    blockRefill_->exchange(blockFields_, refillEdge_, refillGhost_);
    for (std::size_t k = 0; k < n; ++k) blockCouplings_[k]->fillAllLinks(blocks_[k]->current());
    const double t4 = wallSeconds();
    timers_.add(Stage::Links, t4 - t3);
    for (auto& b : blocks_) {
        b->updateColumns(0, b->frame().nx);
        b->swap();
    }
    const double t5 = wallSeconds();
    timers_.add(Stage::Interior, t5 - t4);
    blockLoads_.clear();
    for (const auto& c : blockCouplings_)
        blockLoads_.push_back(
            {&c->forces(), &c->split(), &c->splitFirst(), &c->splitCount(), &c->linkLoads(), c->frame().y0});
    const UnitConverter u = setup_.units();
    exchange_->reduceHydroBlocks(*particles_, blockLoads_, u.forceToSI(1.0), u.forceToSI(1.0) * setup_.dx);
    timers_.add(Stage::ForceReduce, wallSeconds() - t5);
    const double t = time();
    for (long k = 0; k < substeps_; ++k) advanceParticles(t + static_cast<double>(k) * dem_.dt);
    exchange_->forward(*particles_);
    ++step_;
}

void Simulation::couplingMass(double& covered, double& refilled) {
    covered = refilled = 0.0;
    if (coupling_) {
        std::vector<double> c(static_cast<std::size_t>(coupling_->frame().nx), 0.0), r(c);
        coupling_->continueMassColumns(c.data(), r.data());
        covered = columnOrderedSum(comm_, layout_, c);
        refilled = columnOrderedSum(comm_, layout_, r);
        return;
    }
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

void Simulation::couplingMassPlane(bool refilled, std::vector<double>& plane) const {
    plane.clear();
    auto take = [&](const coupling::SolidCoupling& c, int row) {
        const std::vector<double>& m = refilled ? c.stats().refilledMass : c.stats().coveredMass;
        const std::size_t nx = static_cast<std::size_t>(c.frame().nx),
                          ny = static_cast<std::size_t>(c.frame().ny);
        for (std::size_t x = 0; x < nx; ++x) plane.push_back(m[x * ny + static_cast<std::size_t>(row)]);
    };
    if (coupling_)
        for (int y = 0; y < setup_.ny; ++y) take(*coupling_, y);
    for (const RowRun& run : rowRuns_) take(*blockCouplings_[static_cast<std::size_t>(run.block)], run.row);
}

std::vector<double> Simulation::couplingMassCells(std::size_t block, const std::vector<double>& plane) const {
    const coupling::SolidCoupling& c = coupling_ ? *coupling_ : *blockCouplings_[block];
    const std::size_t nx = static_cast<std::size_t>(c.frame().nx),
                      ny = static_cast<std::size_t>(c.frame().ny);
    std::vector<double> cells(nx * ny);
    std::size_t k = 0;
    if (coupling_) {
        for (std::size_t y = 0; y < ny; ++y)
            for (std::size_t x = 0; x < nx; ++x) cells[x * ny + y] = plane[k++];
        return cells;
    }
    for (const RowRun& run : rowRuns_) { // the plane's runs in order; block `block`'s rows among them
        const std::size_t w =
            static_cast<std::size_t>(blocks_[static_cast<std::size_t>(run.block)]->frame().nx);
        if (static_cast<std::size_t>(run.block) == block)
            for (std::size_t x = 0; x < w; ++x)
                cells[x * ny + static_cast<std::size_t>(run.row)] = plane[k + x];
        k += w;
    }
    return cells;
}

void Simulation::blockMacroscopic() {
    std::vector<std::size_t> at; // where each block's cells start in the scratch
    std::size_t n = 0;
    for (const auto& b : blocks_) {
        at.push_back(n);
        n += static_cast<std::size_t>(b->frame().nx) * static_cast<std::size_t>(b->frame().ny);
    }
    blockRho_.resize(n);
    blockUx_.resize(n);
    blockUy_.resize(n);
    std::vector<double> r, x, y;
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
        blocks_[k]->macroscopic(r, x, y);
        if (!blockCouplings_.empty()) blockCouplings_[k]->paintSolid(r, x, y);
        std::copy(r.begin(), r.end(), blockRho_.begin() + static_cast<std::ptrdiff_t>(at[k]));
        std::copy(x.begin(), x.end(), blockUx_.begin() + static_cast<std::ptrdiff_t>(at[k]));
        std::copy(y.begin(), y.end(), blockUy_.begin() + static_cast<std::ptrdiff_t>(at[k]));
    }
    rho_.resize(n);
    ux_.resize(n);
    uy_.resize(n);
    std::size_t o = 0;
    for (const RowRun& run : rowRuns_) {
        const std::size_t k = static_cast<std::size_t>(run.block);
        const int w = blocks_[k]->frame().nx;
        const auto from = static_cast<std::ptrdiff_t>(at[k] + static_cast<std::size_t>(run.row) *
                                                                  static_cast<std::size_t>(w));
        std::copy_n(blockRho_.begin() + from, w, rho_.begin() + static_cast<std::ptrdiff_t>(o));
        std::copy_n(blockUx_.begin() + from, w, ux_.begin() + static_cast<std::ptrdiff_t>(o));
        std::copy_n(blockUy_.begin() + from, w, uy_.begin() + static_cast<std::ptrdiff_t>(o));
        o += static_cast<std::size_t>(w);
    }
}

double Simulation::localMaxSpeed(int& gx, int& gy) const {
    int x = 0, y = 0;
    gx = gy = 0;
    if (fluid_) {
        const double u = fluid_->maxSpeed(x, y);
        gx = layout_.begin(rank_) + x;
        gy = y;
        return u;
    }
    double best = 0.0;
    for (const auto& b : blocks_) {
        const double u = b->maxSpeed(x, y);
        if (std::isnan(u) || u > best) {
            best = u;
            gx = b->frame().x0 + x;
            gy = b->frame().y0 + y;
            if (std::isnan(u)) break;
        }
    }
    return best;
}

bool Simulation::localFinite() const {
    if (fluid_) return fluid_->allFinite();
    return std::all_of(blocks_.begin(), blocks_.end(), [](const auto& b) { return b->allFinite(); });
}

std::size_t Simulation::fluidBytes() const {
    std::size_t n = fluid_ ? fluid_->bytes() : 0;
    for (const auto& b : blocks_) n += b->bytes();
    return n;
}

std::vector<io::FieldBox> Simulation::fieldBoxes() const {
    if (!blockLayout_) return {{layout_.begin(rank_), 0, layout_.width(rank_), setup_.ny}};
    std::vector<io::FieldBox> boxes;
    for (const auto& b : blocks_)
        boxes.push_back({b->frame().x0, b->frame().y0, b->frame().nx, b->frame().ny});
    return boxes;
}

void Simulation::populationPlane(int i, std::vector<double>& plane) const {
    plane.clear();
    if (fluid_) {
        const PopulationField& f = fluid_->current();
        for (int y = 0; y < f.ny(); ++y)
            for (int x = 0; x < f.nx(); ++x) plane.push_back(f.dir(i)[f.index(x, y)]);
        return;
    }
    for (const RowRun& run : rowRuns_) {
        const PopulationField& f = blocks_[static_cast<std::size_t>(run.block)]->current();
        for (int x = 0; x < f.nx(); ++x) plane.push_back(f.dir(i)[f.index(x, run.row)]);
    }
}

void Simulation::setPopulationPlane(int i, const std::vector<double>& plane) {
    std::size_t k = 0;
    if (fluid_) {
        PopulationField& f = fluid_->current();
        for (int y = 0; y < f.ny(); ++y)
            for (int x = 0; x < f.nx(); ++x) f.dir(i)[f.index(x, y)] = plane[k++];
        return;
    }
    for (const RowRun& run : rowRuns_) {
        PopulationField& f = blocks_[static_cast<std::size_t>(run.block)]->current();
        for (int x = 0; x < f.nx(); ++x) f.dir(i)[f.index(x, run.row)] = plane[k++];
    }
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
    if (!blockLayout_) return "  strips         " + layout_.describe() + halo + "\n";
    std::string counts;
    for (int r = 0; r < ranks_; ++r) counts += log::cat(r ? " " : "", blockLayout_->owned(r).size());
    return log::cat("  decomposition  METIS blocks of ", block_, " x ", block_,
                    " cells: ", blockLayout_->blocks(), " (", blockLayout_->blocksX(), " x ",
                    blockLayout_->blocksY(), "), by rank: ", counts, halo, "\n");
}

} // namespace lbdem
