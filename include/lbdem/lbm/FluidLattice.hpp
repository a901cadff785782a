// FluidLattice<L>: the populations of one strip, slab or block of stencil L (two fields, pull
// scheme), its boundary links and its collision kernel. Serial: the halo is filled from outside
// (decomposition/) between fillLocalGhosts() and the update of the edge columns (planes). Lattice
// units throughout. A "column" is everything at one local x (a 2D column, a 3D y-z plane).
// Invariant: current() holds post-collision populations of the interior; ghosts are scratch.
#pragma once

#include <algorithm>
#include <array>
#include <functional>
#include <vector>

#include "lbdem/lbm/Boundary.hpp"
#include "lbdem/lbm/Collision.hpp"
#include "lbdem/lbm/PopulationField.hpp"

namespace lbdem {

template <class L> class FluidLattice {
public:
    static constexpr int D = L::D;
    using Cell = std::array<int, D>;
    using Vec = std::array<double, D>;
    /// The initial state at a global cell: density and velocity (lattice units).
    using State = std::function<void(const Cell&, double&, Vec&)>;

    FluidLattice(const BlockFrame& frame, const CollisionParams& collision, const BoundarySpec& boundaries,
                 StoreMode stores = StoreMode::Cached);
    FluidLattice(const FluidLattice&) = delete; // src_/dst_ point into this object
    FluidLattice& operator=(const FluidLattice&) = delete;

    const BlockFrame& frame() const { return frame_; }
    const CollisionParams& collision() const { return params_; }
    StoreMode stores() const { return stores_; } // Cached or Streaming
    /// Every population of both fields zero (ghosts too), as allocated.
    void clear() {
        a_.clear();
        b_.clear();
    }
    /// Another store mode for the update (the same bits in either).
    void setStores(StoreMode stores) {
        stores_ = stores == StoreMode::Streaming ? stores : StoreMode::Cached;
        kernel_ = selectStreamCollide<L>(params_, stores_);
    }
    PopulationField<L>& current() { return *src_; }
    /// The field the update writes (current() after the swap).
    PopulationField<L>& next() { return *dst_; }
    const PopulationField<L>& current() const { return *src_; }

    /// Sets every interior cell to equilibrium at the state of its global cell.
    void initialise(const State& state);
    void initialise(const std::function<void(int, int, double&, double&, double&)>& state) requires(D == 2) {
        initialise(State([&](const Cell& x, double& rho, Vec& u) { state(x[0], x[1], rho, u[0], u[1]); }));
    }

    // The step, in order: fillLocalGhosts, updateInterior (halo in flight), [halo arrives],
    // fillAfterHalo, updateEdges, swap.
    void fillLocalGhosts(long step) { links_.fillLocal(*src_, step); }
    void fillAfterHalo() { links_.fillAfterHalo(*src_); }
    void updateColumns(int x0, int x1) { kernel_(*src_, *dst_, x0, x1, params_); }
    /// Interior: columns [w, nx - w) with w = edgeWidth() (1, or 2 with particles: their late
    /// link fills reach one column further); edges: the rest, after the halo.
    void updateInterior() {
        if (frame_.nx > 2 * edge_) updateColumns(edge_, frame_.nx - edge_);
    }
    void updateEdges() {
        const int w = std::min(edge_, frame_.nx);
        updateColumns(0, w);
        if (frame_.nx > w) updateColumns(std::max(w, frame_.nx - edge_), frame_.nx);
    }
    void setEdgeWidth(int w) { edge_ = w; }
    int edgeWidth() const { return edge_; }
    /// Cells where mask[c] >= 0 (PopulationField indexing) are solid: left out of the mass.
    void setSolidMask(const std::vector<int>* mask) { mask_ = mask; }
    void swap() { std::swap(src_, dst_); }

    /// Density and velocity of the interior, x fastest ([ny][nx], [nz][ny][nx]: the snapshots' layout).
    void macroscopic(std::vector<double>& rho, std::array<std::vector<double>, D>& u) const;
    void macroscopic(std::vector<double>& rho, std::vector<double>& ux, std::vector<double>& uy) const
        requires(D == 2);
    /// Per-column sum of density (mass bookkeeping).
    void columnMass(std::vector<double>& mass) const;
    /// The Q per-column sums of columnMass, continued over this frame's rows: sums[i * stride + x]
    /// (x local) holds the running sum of direction i in column x below the frame on entry and
    /// including it on return, added in the same order as columnMass (no mask: fluid only).
    void continueColumnSums(double* sums, int stride) const;
    /// With a solid mask: the one running sum per column of columnMass (fluid cells, each cell's
    /// populations in turn), continued over this frame's rows (sums[x] in and out).
    void continueMaskedColumnSums(double* sums) const;
    double maxSpeed() const {
        Cell at;
        return maxSpeed(at);
    }
    /// The largest speed and the local cell where it is reached (the first non-finite one if any: NaN).
    double maxSpeed(Cell& at) const;
    double maxSpeed(int& xAt, int& yAt) const requires(D == 2) {
        Cell at;
        const double u = maxSpeed(at);
        xAt = at[0];
        yAt = at[1];
        return u;
    }
    /// Is every interior population finite? (cheap watchdog)
    bool allFinite() const;

    std::vector<int> boundaryWholeCellReads() const { return links_.wholeCellReads(); }
    std::size_t bytes() const { return a_.bytes() + b_.bytes(); }

private:
    /// Calls fn(first cell of the line) for every line (contiguous run along the last axis) of
    /// local column x; a 2D column is one line.
    template <class Fn> void forLines(int x, Fn&& fn) const {
        if constexpr (D == 2)
            fn(src_->index(x, 0));
        else
            for (int y = 0; y < frame_.ny; ++y) fn(src_->index(x, y, 0));
    }
    int lineLength() const { return frame_.size(D - 1); }

    BlockFrame frame_;
    CollisionParams params_;
    StoreMode stores_;
    StreamCollideFn<L> kernel_;
    PopulationField<L> a_, b_;
    PopulationField<L>* src_;
    PopulationField<L>* dst_;
    BoundaryLinks<L> links_;
    int edge_ = 1;
    const std::vector<int>* mask_ = nullptr;
};

} // namespace lbdem
