#include "lbdem/decomposition/LatticeBlocks.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace lbdem {
namespace {

// The store mode for Auto, chosen by measurement on this very lattice: which mode is faster depends on
// the host, not only on the size. On the Intel Xeon VM streaming stores gained 14-36 % from 1000^2 up
// (and lost 1.6x at 600^2); on the AMD EPYC VM they lost half the speed at 2000^2 (92 against 202
// MLUPS at -np 1), where a rule by size (a quarter of the last-level cache) chose them. So every rank
// runs whole fluid steps of its blocks in both modes, cache and stream alternating (kPairs pairs, each sample
// long enough to time: at least kSample seconds), all ranks at once (they share the memory), and the slowest
// rank's time of each sample counts; streaming is kept only if its median is 10 % below the cache's:
// the trial's samples scatter by +-10 % on the VMs, and a mode within that of the other gains nothing
// worth the risk, so that the default is never slower than "cache" beyond the noise (docs/performance.md).
// The populations are the rest state for the trial, and every one is zero again after it (as
// allocated): no result depends on the trial.
constexpr int kPairs = 7;
constexpr double kSample = 2e-3, kMargin = 0.9;

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

} // namespace

template <class L> void LatticeBlocks<L>::measureStores(MPI_Comm comm) {
    for (auto& b : blocks_)
        b->initialise(typename Lattice::State([](const Cell&, double& rho, std::array<double, D>& u) {
            rho = 1.0;
            u.fill(0.0);
        }));
    // whole fluid steps (halo, boundaries, update, swap): what the run does with the populations the
    // update wrote (the halo packs them, the boundaries read them) pays for where they went
    StageTimers scratch;
    auto steps = [&](StoreMode m, int n) {
        for (auto& b : blocks_) b->setStores(m);
        MPI_Barrier(comm);
        const double t0 = wallSeconds();
        for (int k = 0; k < n; ++k) step(0, scratch);
        double t = wallSeconds() - t0;
        MPI_Allreduce(MPI_IN_PLACE, &t, 1, MPI_DOUBLE, MPI_MAX, comm);
        return t;
    };
    steps(StoreMode::Cached, 1); // warm-up: pages touched, the clock up
    const double one = steps(StoreMode::Cached, 1);
    const int n = static_cast<int>(std::clamp(std::ceil(kSample / std::max(one, 1e-9)), 1.0, 1e5));
    std::vector<double> cache, stream;
    for (int p = 0; p < kPairs; ++p) {
        cache.push_back(steps(StoreMode::Cached, n) / n);
        stream.push_back(steps(StoreMode::Streaming, n) / n);
    }
    storesTrial_ = {median(cache), median(stream)};
    stores_ = storesTrial_[1] < kMargin * storesTrial_[0] ? StoreMode::Streaming : StoreMode::Cached;
    for (auto& b : blocks_) {
        b->setStores(stores_);
        b->clear(); // every population zero again, ghosts too: as allocated, whatever the trial wrote
    }
    std::ostringstream s;
    s << "auto: measured on this lattice, a step " << 1e3 * storesTrial_[0] << " ms with cache, "
      << 1e3 * storesTrial_[1] << " ms with stream (medians of " << kPairs << " alternating samples of " << n
      << " step(s), the slowest rank's; stream kept only if "
      << static_cast<int>(std::lround(100 * (1 - kMargin))) << " % faster)";
    storesReason_ = s.str();
}

template <class L>
LatticeBlocks<L>::LatticeBlocks(MPI_Comm comm, const BlockLayout& layout, const CollisionParams& collision,
                                const BoundarySpec& boundaries, bool allNine, int edgeWidth,
                                StoreMode stores) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    stores_ = stores == StoreMode::Auto ? StoreMode::Cached : stores;
    storesReason_ = std::string("fluid.stores = \"") + name(stores) + "\"";
    for (int id : layout.owned(rank)) {
        blocks_.push_back(std::make_unique<Lattice>(layout.frame(id), collision, boundaries, stores_));
        blocks_.back()->setEdgeWidth(edgeWidth);
        const_.push_back(blocks_.back().get());
        fields_.push_back(&blocks_.back()->current());
    }
    halo_ = std::make_unique<BlockHalo<L>>(comm, layout, fields_, allNine);
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
        HaloOverlap o = halo_->overlap(k);
        if (o == HaloOverlap::Sides && blocks_[k]->frame().nx < 2 * edgeWidth) o = HaloOverlap::Remote;
        overlap_.push_back(o);
    }
    // the output order: every row (3D: line along x) of every block, sorted by global z, then y,
    // then column
    for (std::size_t k = 0; k < blocks_.size(); ++k)
        for (int row = 0; row < blocks_[k]->frame().ny * blocks_[k]->frame().nz; ++row)
            rowRuns_.push_back({static_cast<int>(k), row});
    auto globalRow = [&](const RowRun& r) { // (z, y) of the run, as one number
        const BlockFrame& f = blocks_[static_cast<std::size_t>(r.block)]->frame();
        const long y = f.y0 + r.row % f.ny, z = f.z0 + r.row / f.ny;
        return z * layout.ny() + y;
    };
    std::sort(rowRuns_.begin(), rowRuns_.end(), [&](const RowRun& a, const RowRun& b) {
        const BlockFrame &fa = blocks_[static_cast<std::size_t>(a.block)]->frame(),
                         &fb = blocks_[static_cast<std::size_t>(b.block)]->frame();
        const long ra = globalRow(a), rb = globalRow(b);
        return ra != rb ? ra < rb : fa.x0 < fb.x0;
    });
    if (stores == StoreMode::Auto) measureStores(comm); // collective
}

template <class L> void LatticeBlocks<L>::initialise(const typename Lattice::State& state) {
    for (auto& b : blocks_) b->initialise(state);
}

template <class L> void LatticeBlocks<L>::step(long step, StageTimers& timers) {
    const std::vector<PopulationField<L>*>& f = current();
    StageClock clock(timers, Stage::Boundaries);
    halo_->start(f);
    for (auto& b : blocks_) b->fillLocalGhosts(step);
    clock.to(Stage::Interior);
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
        Lattice& b = *blocks_[k];
        if (overlap_[k] == HaloOverlap::Local) {
            b.fillAfterHalo();
            b.updateColumns(0, b.frame().nx);
        } else if (overlap_[k] == HaloOverlap::Sides) {
            b.updateInterior();
        }
    }
    clock.to(Stage::HaloWait);
    halo_->finish(f);
    clock.to(Stage::Edges);
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
        Lattice& b = *blocks_[k];
        if (overlap_[k] == HaloOverlap::Sides) {
            b.fillAfterHalo();
            b.updateEdges();
        } else if (overlap_[k] == HaloOverlap::Remote) {
            b.fillAfterHalo();
            b.updateColumns(0, b.frame().nx);
        }
    }
    swap();
}

template <class L> std::vector<BlockFrame> LatticeBlocks<L>::frames() const {
    std::vector<BlockFrame> out;
    for (const auto& b : blocks_) out.push_back(b->frame());
    return out;
}

template <class L>
void LatticeBlocks<L>::macroscopic(std::vector<double>& rho, std::array<std::vector<double>, D>& u,
                                   const Paint& paint) {
    std::size_t n = 0;
    for (const auto& b : blocks_) {
        std::size_t c = 1;
        for (int d = 0; d < D; ++d) c *= static_cast<std::size_t>(b->frame().size(d));
        n += c;
    }
    rho.resize(n);
    for (auto& v : u) v.resize(n);
    if (blocks_.size() == 1) { // one block (a strip, a slab): its fields are the rank's
        blocks_[0]->macroscopic(rho, u);
        if (paint) paint(0, rho, u);
        return;
    }
    // each block's rows go where its row runs fall in the rank's order
    std::vector<std::vector<std::size_t>> where(blocks_.size());
    std::size_t o = 0;
    for (const RowRun& run : rowRuns_) {
        where[static_cast<std::size_t>(run.block)].push_back(o);
        o += static_cast<std::size_t>(blocks_[static_cast<std::size_t>(run.block)]->frame().nx);
    }
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
        blocks_[k]->macroscopic(r_, u_);
        if (paint) paint(k, r_, u_);
        const std::size_t w = static_cast<std::size_t>(blocks_[k]->frame().nx);
        for (std::size_t row = 0; row < where[k].size(); ++row) {
            const auto from = static_cast<std::ptrdiff_t>(row * w),
                       to = static_cast<std::ptrdiff_t>(where[k][row]);
            std::copy_n(r_.begin() + from, w, rho.begin() + to);
            for (int d = 0; d < D; ++d) std::copy_n(u_[d].begin() + from, w, u[d].begin() + to);
        }
    }
}

template <class L>
void LatticeBlocks<L>::macroscopic(std::vector<double>& rho, std::vector<double>& ux, std::vector<double>& uy,
                                   const Paint2& paint) requires(D == 2) {
    std::array<std::vector<double>, 2> u{std::move(ux), std::move(uy)};
    Paint p;
    if (paint)
        p = [&](std::size_t k, std::vector<double>& r, std::array<std::vector<double>, 2>& v) {
            paint(k, r, v[0], v[1]);
        };
    macroscopic(rho, u, p);
    ux = std::move(u[0]);
    uy = std::move(u[1]);
}

template <class L> void LatticeBlocks<L>::populationPlane(int i, std::vector<double>& plane) const {
    plane.clear();
    for (const RowRun& run : rowRuns_) {
        const PopulationField<L>& f = blocks_[static_cast<std::size_t>(run.block)]->current();
        const double* d = f.dir(i);
        for (int x = 0; x < f.nx(); ++x) plane.push_back(d[f.index(cellOf(run, x))]);
    }
}

template <class L> void LatticeBlocks<L>::setPopulationPlane(int i, const std::vector<double>& plane) {
    std::size_t k = 0;
    for (const RowRun& run : rowRuns_) {
        PopulationField<L>& f = blocks_[static_cast<std::size_t>(run.block)]->current();
        double* d = f.dir(i);
        for (int x = 0; x < f.nx(); ++x) d[f.index(cellOf(run, x))] = plane[k++];
    }
}

template <class L>
void LatticeBlocks<L>::plane(const std::function<double(std::size_t, int, int)>& take,
                             std::vector<double>& out) const requires(D == 2) {
    out.clear();
    for (const RowRun& run : rowRuns_) {
        const std::size_t k = static_cast<std::size_t>(run.block);
        for (int x = 0; x < blocks_[k]->frame().nx; ++x) out.push_back(take(k, x, run.row));
    }
}

template <class L>
void LatticeBlocks<L>::unplane(const std::vector<double>& in,
                               const std::function<void(std::size_t, int, int, double)>& put) const
    requires(D == 2) {
    std::size_t n = 0;
    for (const RowRun& run : rowRuns_) {
        const std::size_t k = static_cast<std::size_t>(run.block);
        for (int x = 0; x < blocks_[k]->frame().nx; ++x) put(k, x, run.row, in[n++]);
    }
}

template <class L> double LatticeBlocks<L>::maxSpeed(Cell& global) const {
    Cell at;
    global.fill(0);
    double best = 0.0;
    for (const auto& b : blocks_) {
        const double u = b->maxSpeed(at);
        if (std::isnan(u) || u > best) {
            best = u;
            for (int d = 0; d < D; ++d) global[d] = b->frame().origin(d) + at[d];
            if (std::isnan(u)) break;
        }
    }
    return best;
}

template <class L> bool LatticeBlocks<L>::allFinite() const {
    return std::all_of(blocks_.begin(), blocks_.end(), [](const auto& b) { return b->allFinite(); });
}

template <class L> std::size_t LatticeBlocks<L>::bytes() const {
    std::size_t n = 0;
    for (const auto& b : blocks_) n += b->bytes();
    return n;
}

template class LatticeBlocks<D2Q9>;
template class LatticeBlocks<D3Q19>;

} // namespace lbdem
