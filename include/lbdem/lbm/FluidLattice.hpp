// FluidLattice: the populations of one strip or block (two fields, pull scheme), its boundary
// links and its collision kernel. Serial: the halo is filled from outside (decomposition/) between
// fillLocalGhosts() and the update of the edge columns. Lattice units throughout.
// Invariant: current() holds post-collision populations of the interior; ghosts are scratch.
#pragma once

#include <algorithm>
#include <functional>
#include <vector>

#include "lbdem/lbm/Boundary.hpp"
#include "lbdem/lbm/Collision.hpp"
#include "lbdem/lbm/PopulationField.hpp"

namespace lbdem {

class FluidLattice {
public:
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
        kernel_ = selectStreamCollide<D2Q9>(params_, stores_);
    }
    PopulationField<D2Q9>& current() { return *src_; }
    /// The field the update writes (current() after the swap).
    PopulationField<D2Q9>& next() { return *dst_; }
    const PopulationField<D2Q9>& current() const { return *src_; }

    /// Sets every interior cell to equilibrium at (rho, ux, uy)(global x, y).
    void initialise(const std::function<void(int, int, double&, double&, double&)>& state);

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

    /// Density and velocity of the interior, row-major [ny][nx] (the layout of the snapshots).
    void macroscopic(std::vector<double>& rho, std::vector<double>& ux, std::vector<double>& uy) const;
    /// Per-column sum of density (mass bookkeeping) and the largest speed, lattice units.
    void columnMass(std::vector<double>& mass) const;
    /// The nine per-column sums of columnMass, continued over this frame's rows: sums[i * stride + x]
    /// (x local) holds the running sum of direction i in column x below the frame on entry and
    /// including it on return, added in the same order as columnMass (no mask: fluid only).
    void continueColumnSums(double* sums, int stride) const;
    /// With a solid mask: the one running sum per column of columnMass (fluid cells, each cell's
    /// nine populations in turn), continued over this frame's rows (sums[x] in and out).
    void continueMaskedColumnSums(double* sums) const;
    double maxSpeed() const {
        int x, y;
        return maxSpeed(x, y);
    }
    /// The same, and the local cell where it is reached (the first non-finite one if any: NaN).
    double maxSpeed(int& xAt, int& yAt) const;
    /// Is every interior population finite? (cheap watchdog)
    bool allFinite() const;

    std::vector<int> boundaryWholeCellReads() const { return links_.wholeCellReads(); }
    std::size_t bytes() const { return a_.bytes() + b_.bytes(); }

private:
    BlockFrame frame_;
    CollisionParams params_;
    StoreMode stores_;
    StreamCollideFn<D2Q9> kernel_;
    PopulationField<D2Q9> a_, b_;
    PopulationField<D2Q9>* src_;
    PopulationField<D2Q9>* dst_;
    BoundaryLinks links_;
    int edge_ = 1;
    const std::vector<int>* mask_ = nullptr;
};

} // namespace lbdem
