// LatticeBlocks<L>: this rank's part of the lattice of stencil L, whatever the decomposition: one
// FluidLattice per block the BlockLayout gives this rank (a strip or slab is one block through the
// whole height and depth), their halo, and the order in which their rows (3D: lines along x, by z
// then y) appear in the global fields, x fastest (output, checkpoints, gathers).
// The fluid step overlaps the halo with the work each block can do without it (BlockHalo::overlap):
// a block whose ghosts are all on this rank is updated while the messages travel, a strip's
// columns away from its sides too, the rest after the halo. The same kernel and boundary rules on
// the same ghost values give the same bits on any decomposition.
#pragma once

#include <mpi.h>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lbdem/core/Timer.hpp"
#include "lbdem/decomposition/BlockHalo.hpp"
#include "lbdem/decomposition/BlockPartition.hpp"
#include "lbdem/lbm/FluidLattice.hpp"

namespace lbdem {

template <class L> class LatticeBlocks {
public:
    static constexpr int D = L::D;
    using Cell = std::array<int, D>;
    using Lattice = FluidLattice<L>;
    /// `allNine`: the halo carries every population of a ghost cell (coupled scenes). `edgeWidth`:
    /// the columns on each side of a strip that wait for the halo (FluidLattice::setEdgeWidth).
    /// `stores`: how the update writes (StoreMode); Auto times both modes on these very blocks, all
    /// ranks at once, and keeps streaming only where it is clearly faster (measureStores), the same
    /// choice on every rank. Collective.
    LatticeBlocks(MPI_Comm comm, const BlockLayout& layout, const CollisionParams& collision,
                  const BoundarySpec& boundaries, bool allNine = false, int edgeWidth = 1,
                  StoreMode stores = StoreMode::Auto);
    LatticeBlocks(const LatticeBlocks&) = delete;
    LatticeBlocks& operator=(const LatticeBlocks&) = delete;

    std::size_t size() const { return blocks_.size(); }
    Lattice& operator[](std::size_t k) { return *blocks_[k]; }
    const Lattice& operator[](std::size_t k) const { return *blocks_[k]; }
    const std::vector<const Lattice*>& all() const { return const_; }
    /// The blocks' current populations (in owned order; the pointers change at every swap).
    const std::vector<PopulationField<L>*>& current() {
        for (std::size_t k = 0; k < blocks_.size(); ++k) fields_[k] = &blocks_[k]->current();
        return fields_;
    }
    BlockHalo<L>& halo() { return *halo_; }
    /// May block k do work between halo().start() and finish()? Sides: only a strip's columns
    /// [edgeWidth, nx - edgeWidth) (the frame needs at least 2 x edgeWidth columns).
    HaloOverlap overlap(std::size_t k) const { return overlap_[k]; }

    /// Initial state per global cell, lattice units.
    void initialise(const typename Lattice::State& state);
    void initialise(const std::function<void(int, int, double&, double&, double&)>& state) requires(D == 2) {
        for (auto& b : blocks_) b->initialise(state);
    }
    /// The fluid step of a scene without particles: halo started, domain boundaries; the work that
    /// needs no remote ghost; halo finished; the rest; swap.
    void step(long step, StageTimers& timers);
    void swap() {
        for (auto& b : blocks_) b->swap();
    }

    // --- the global row-major order of this rank's cells ---
    struct RowRun { // one row (3D: the line at local y, z; row = z * ny + y) of one block, in global order
        int block, row;
    };
    /// The frames of this rank's blocks (owned order).
    std::vector<BlockFrame> frames() const;
    /// Density and velocity (lattice units) of this rank's cells in the global order (x fastest);
    /// `paint(k, rho, u)` may change block k's fields (x fastest) first (solid cells).
    using Paint = std::function<void(std::size_t, std::vector<double>&, std::array<std::vector<double>, D>&)>;
    void macroscopic(std::vector<double>& rho, std::array<std::vector<double>, D>& u,
                     const Paint& paint = {});
    /// 2D: the same with the velocity's components apart.
    using Paint2 =
        std::function<void(std::size_t, std::vector<double>&, std::vector<double>&, std::vector<double>&)>;
    void macroscopic(std::vector<double>& rho, std::vector<double>& ux, std::vector<double>& uy,
                     const Paint2& paint = {}) requires(D == 2);
    /// Population i of this rank's cells in the global row-major order (checkpoints), and back.
    void populationPlane(int i, std::vector<double>& plane) const;
    void setPopulationPlane(int i, const std::vector<double>& plane);
    /// Per-cell values held block by block (index x * ny + y of block k) in the global row-major
    /// order over this rank's cells, and back (`take` and `put` read and write block k's values).
    void plane(const std::function<double(std::size_t k, int x, int y)>& take, std::vector<double>& out) const
        requires(D == 2);
    void unplane(const std::vector<double>& in,
                 const std::function<void(std::size_t k, int x, int y, double)>& put) const requires(D == 2);

    /// The largest lattice speed of this rank's cells and the global cell where it is reached
    /// (NaN at the first non-finite one).
    double maxSpeed(Cell& global) const;
    double maxSpeed(int& gx, int& gy) const requires(D == 2) {
        Cell at;
        const double u = maxSpeed(at);
        gx = at[0];
        gy = at[1];
        return u;
    }
    bool allFinite() const;
    std::size_t bytes() const;
    /// The store mode of the update (Cached or Streaming) and why, for the log and run.json.
    StoreMode stores() const { return stores_; }
    const std::string& storesReason() const { return storesReason_; }
    /// Auto's trial: seconds a fluid step took with cache and with stream stores (medians, the
    /// slowest rank's; zero when the mode was given).
    const std::array<double, 2>& storesTrial() const { return storesTrial_; }

private:
    std::vector<std::unique_ptr<Lattice>> blocks_;
    std::vector<const Lattice*> const_;
    std::vector<PopulationField<L>*> fields_;
    std::unique_ptr<BlockHalo<L>> halo_;
    std::vector<HaloOverlap> overlap_;
    std::vector<RowRun> rowRuns_;
    std::vector<double> r_; // scratch: one block's fields
    std::array<std::vector<double>, D> u_;
    /// The local cell of position `at` in row run `run` of its block.
    Cell cellOf(const RowRun& run, int x) const {
        Cell c;
        c[0] = x;
        if constexpr (D == 2) {
            c[1] = run.row;
        } else {
            const int ny = blocks_[static_cast<std::size_t>(run.block)]->frame().ny;
            c[1] = run.row % ny;
            c[2] = run.row / ny;
        }
        return c;
    }
    /// Auto: both modes timed by fluid steps of the rest state; every population zero again after.
    void measureStores(MPI_Comm comm);

    StoreMode stores_ = StoreMode::Cached;
    std::string storesReason_;
    std::array<double, 2> storesTrial_{};
};

} // namespace lbdem
