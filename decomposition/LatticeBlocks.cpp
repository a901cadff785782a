#include "lbdem/decomposition/LatticeBlocks.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace lbdem {
namespace {

// The store mode for Auto: streaming when the populations of every rank on this node (both fields,
// ghosts included) exceed a quarter of the last-level cache. Measured on the 2-core VM (L3 reported
// as 480 MiB, shared with other tenants): at one rank 600^2 (52 MB) runs 1.6x faster with ordinary
// stores, 864^2 (108 MB) breaks even, 1000^2 and up run 1.1-1.2x faster streaming.
StoreMode chooseStores(MPI_Comm comm, const BlockLayout& layout, int rank, StoreMode asked,
                       std::string& why) {
    if (asked != StoreMode::Auto) {
        why = std::string("fluid.stores = \"") + name(asked) + "\"";
        return asked;
    }
    double bytes = 0.0;
    for (int id : layout.owned(rank)) {
        const BlockFrame f = layout.frame(id);
        bytes += 2.0 * d2q9::Q * sizeof(double) * (f.nx + 2.0) * (f.ny + 2.0);
    }
    MPI_Comm node = MPI_COMM_NULL;
    MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, rank, MPI_INFO_NULL, &node);
    double nodeBytes = bytes;
    MPI_Allreduce(&bytes, &nodeBytes, 1, MPI_DOUBLE, MPI_SUM, node);
    MPI_Comm_free(&node);
    long cache = -1;
#ifdef _SC_LEVEL3_CACHE_SIZE
    cache = sysconf(_SC_LEVEL3_CACHE_SIZE);
#endif
    if (cache <= 0) cache = 32L << 20; // unknown: a typical server's
    const double threshold = 0.25 * static_cast<double>(cache);
    const StoreMode m = nodeBytes > threshold ? StoreMode::Streaming : StoreMode::Cached;
    std::ostringstream s;
    s << "auto: " << nodeBytes / 1048576.0 << " MiB of populations on this node "
      << (m == StoreMode::Streaming ? ">" : "<=") << " " << threshold / 1048576.0
      << " MiB, a quarter of the last-level cache";
    why = s.str();
    return m;
}

} // namespace

LatticeBlocks::LatticeBlocks(MPI_Comm comm, const BlockLayout& layout, const CollisionParams& collision,
                             const BoundarySpec& boundaries, bool allNine, int edgeWidth, StoreMode stores) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    stores_ = chooseStores(comm, layout, rank, stores, storesReason_);
    for (int id : layout.owned(rank)) {
        blocks_.push_back(std::make_unique<FluidLattice>(layout.frame(id), collision, boundaries, stores_));
        blocks_.back()->setEdgeWidth(edgeWidth);
        const_.push_back(blocks_.back().get());
        fields_.push_back(&blocks_.back()->current());
    }
    halo_ = std::make_unique<BlockHalo>(comm, layout, fields_, allNine);
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
        BlockHalo::Overlap o = halo_->overlap(k);
        if (o == BlockHalo::Overlap::Sides && blocks_[k]->frame().nx < 2 * edgeWidth)
            o = BlockHalo::Overlap::Remote;
        overlap_.push_back(o);
    }
    // the output order: every row of every block, sorted by global row, then column
    for (std::size_t k = 0; k < blocks_.size(); ++k)
        for (int row = 0; row < blocks_[k]->frame().ny; ++row) rowRuns_.push_back({static_cast<int>(k), row});
    std::sort(rowRuns_.begin(), rowRuns_.end(), [&](const RowRun& a, const RowRun& b) {
        const BlockFrame &fa = blocks_[static_cast<std::size_t>(a.block)]->frame(),
                         &fb = blocks_[static_cast<std::size_t>(b.block)]->frame();
        return fa.y0 + a.row != fb.y0 + b.row ? fa.y0 + a.row < fb.y0 + b.row : fa.x0 < fb.x0;
    });
}

void LatticeBlocks::initialise(const std::function<void(int, int, double&, double&, double&)>& state) {
    for (auto& b : blocks_) b->initialise(state);
}

void LatticeBlocks::step(long step, StageTimers& timers) {
    const std::vector<PopulationField*>& f = current();
    const double t0 = wallSeconds();
    halo_->start(f);
    for (auto& b : blocks_) b->fillLocalGhosts(step);
    const double t1 = wallSeconds();
    timers.add(Stage::Boundaries, t1 - t0);
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
        FluidLattice& b = *blocks_[k];
        if (overlap_[k] == BlockHalo::Overlap::Local) {
            b.fillAfterHalo();
            b.updateColumns(0, b.frame().nx);
        } else if (overlap_[k] == BlockHalo::Overlap::Sides) {
            b.updateInterior();
        }
    }
    const double t2 = wallSeconds();
    timers.add(Stage::Interior, t2 - t1);
    halo_->finish(f);
    const double t3 = wallSeconds();
    timers.add(Stage::HaloWait, t3 - t2);
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
        FluidLattice& b = *blocks_[k];
        if (overlap_[k] == BlockHalo::Overlap::Sides) {
            b.fillAfterHalo();
            b.updateEdges();
        } else if (overlap_[k] == BlockHalo::Overlap::Remote) {
            b.fillAfterHalo();
            b.updateColumns(0, b.frame().nx);
        }
    }
    swap();
    timers.add(Stage::Edges, wallSeconds() - t3);
}

std::vector<BlockFrame> LatticeBlocks::frames() const {
    std::vector<BlockFrame> out;
    for (const auto& b : blocks_) out.push_back(b->frame());
    return out;
}

void LatticeBlocks::macroscopic(std::vector<double>& rho, std::vector<double>& ux, std::vector<double>& uy,
                                const Paint& paint) {
    std::size_t n = 0;
    for (const auto& b : blocks_)
        n += static_cast<std::size_t>(b->frame().nx) * static_cast<std::size_t>(b->frame().ny);
    rho.resize(n);
    ux.resize(n);
    uy.resize(n);
    if (blocks_.size() == 1) { // one block (a strip): its row-major fields are the rank's
        blocks_[0]->macroscopic(rho, ux, uy);
        if (paint) paint(0, rho, ux, uy);
        return;
    }
    // each block's rows go where its row runs fall in the rank's row-major order
    std::vector<std::vector<std::size_t>> where(blocks_.size());
    std::size_t o = 0;
    for (const RowRun& run : rowRuns_) {
        where[static_cast<std::size_t>(run.block)].push_back(o);
        o += static_cast<std::size_t>(blocks_[static_cast<std::size_t>(run.block)]->frame().nx);
    }
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
        blocks_[k]->macroscopic(r_, x_, y_);
        if (paint) paint(k, r_, x_, y_);
        const std::size_t w = static_cast<std::size_t>(blocks_[k]->frame().nx);
        for (std::size_t row = 0; row < where[k].size(); ++row) {
            const auto from = static_cast<std::ptrdiff_t>(row * w),
                       to = static_cast<std::ptrdiff_t>(where[k][row]);
            std::copy_n(r_.begin() + from, w, rho.begin() + to);
            std::copy_n(x_.begin() + from, w, ux.begin() + to);
            std::copy_n(y_.begin() + from, w, uy.begin() + to);
        }
    }
}

void LatticeBlocks::populationPlane(int i, std::vector<double>& plane) const {
    plane.clear();
    for (const RowRun& run : rowRuns_) {
        const PopulationField& f = blocks_[static_cast<std::size_t>(run.block)]->current();
        const double* d = f.dir(i);
        for (int x = 0; x < f.nx(); ++x) plane.push_back(d[f.index(x, run.row)]);
    }
}

void LatticeBlocks::setPopulationPlane(int i, const std::vector<double>& plane) {
    std::size_t k = 0;
    for (const RowRun& run : rowRuns_) {
        PopulationField& f = blocks_[static_cast<std::size_t>(run.block)]->current();
        double* d = f.dir(i);
        for (int x = 0; x < f.nx(); ++x) d[f.index(x, run.row)] = plane[k++];
    }
}

void LatticeBlocks::plane(const std::function<double(std::size_t, int, int)>& take,
                          std::vector<double>& out) const {
    out.clear();
    for (const RowRun& run : rowRuns_) {
        const std::size_t k = static_cast<std::size_t>(run.block);
        for (int x = 0; x < blocks_[k]->frame().nx; ++x) out.push_back(take(k, x, run.row));
    }
}

void LatticeBlocks::unplane(const std::vector<double>& in,
                            const std::function<void(std::size_t, int, int, double)>& put) const {
    std::size_t n = 0;
    for (const RowRun& run : rowRuns_) {
        const std::size_t k = static_cast<std::size_t>(run.block);
        for (int x = 0; x < blocks_[k]->frame().nx; ++x) put(k, x, run.row, in[n++]);
    }
}

double LatticeBlocks::maxSpeed(int& gx, int& gy) const {
    int x = 0, y = 0;
    gx = gy = 0;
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

bool LatticeBlocks::allFinite() const {
    return std::all_of(blocks_.begin(), blocks_.end(), [](const auto& b) { return b->allFinite(); });
}

std::size_t LatticeBlocks::bytes() const {
    std::size_t n = 0;
    for (const auto& b : blocks_) n += b->bytes();
    return n;
}

} // namespace lbdem
