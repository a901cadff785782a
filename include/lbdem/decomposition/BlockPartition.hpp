// BlockPartition: the lattice cut into square blocks of B x B cells and the block graph split into
// N parts by METIS (k-way), the alternative to strips for high rank counts: vertex weight = the
// block's cost (cells x t_cell + the grains whose centre lies in it x t_grain), edge weight = the
// halo bytes a cut between two blocks costs per lattice step (both directions: all nine populations
// of a face cell, as the coupled halo sends; one population through a corner). Pure arithmetic
// and METIS, no MPI: every rank can build the same partition from the same inputs.
//
// BlockLayout is the solver's decomposition, strips and METIS blocks alike: the blocks, their frames
// and owners, as a Partitioner made them; lbdem-partition (docs/scaling.md) compares partitions with
// strips.
#pragma once

#include <string>
#include <vector>

#include "lbdem/decomposition/StripLayout.hpp"
#include "lbdem/lbm/Frame.hpp"

namespace lbdem {

struct PartitionMetrics {
    int parts = 0;
    double imbalance = 0.0;   // largest part cost / mean part cost
    double haloBytes = 0.0;   // per lattice step, all cuts, both directions
    double maxPartHalo = 0.0; // per lattice step, the part with the most
    int maxNeighbours = 0;    // parts one part exchanges with (strips: 2)
    bool feasible = true;     // strips: every strip at least `minWidth` columns
};

class BlockGraph {
public:
    /// nx x ny cells in blocks of `block` x `block` (the last row and column of blocks may be
    /// smaller); `cellCost` per cell, plus `pointCost` at each point (x, y in cells: the grains).
    /// 3D: nz > 1 layers in cubes of `block` cells (no points).
    BlockGraph(int nx, int ny, int block, double cellCost,
               const std::vector<std::pair<double, double>>& points, double pointCost, int nz = 1);

    int blocks() const { return bx_ * by_ * bz_; }
    /// METIS k-way partition into `parts` (block -> part), each part's share of the total cost in
    /// proportion to `shares` (empty: equal); throws std::runtime_error if METIS fails.
    std::vector<int> partition(int parts, const std::vector<double>& shares = {}) const;
    /// Replaces the blocks' costs (measured: the load balance).
    void setCosts(const std::vector<double>& cost) { cost_ = cost; }
    /// The blocks' costs (by block id = i * blocks in y + j): cells x cellCost plus the points'.
    const std::vector<double>& costs() const { return cost_; }
    PartitionMetrics metrics(const std::vector<int>& part, int parts) const;
    /// Strips of whole columns balanced on the same costs (StripLayout), measured the same way.
    PartitionMetrics strips(int parts, int minWidth) const;

private:
    int nx_, ny_, nz_, block_, bx_, by_, bz_;
    std::vector<double> cost_;       // per block
    std::vector<double> columnCost_; // per lattice column (for strips)
    std::vector<int> xadj_, adjncy_; // CSR block graph (8 neighbours)
    std::vector<double> edgeBytes_;  // per adjncy entry
};

/// This rank's part of the lattice and the particle domain, whatever the partitioner (Partitioner.hpp):
/// a grid of rectangular blocks (block column i spans global columns [columnStart(i), columnStart(i + 1)),
/// block row j rows [rowStart(j), rowStart(j + 1)); id = i * blocksY + j), each owned by one rank.
/// A strip is one full-height block per rank (the halo never wraps y: a periodic y is the frame's own
/// boundary rule); METIS blocks are the partitioner's units. Deterministic: every rank computes the
/// same layout from the same inputs.
class BlockLayout {
public:
    /// Blocks cut at `xs` and `ys` (first 0, last nx or ny), block id owned by `owners[id]` of `ranks`;
    /// the halo wraps x (y) where `periodicX` (`periodicY`).
    /// 3D: cut at `zs` too (first 0, last nz; 2D: {0, 1}), the halo wrapping z where `periodicZ`;
    /// block (i, j, k) has id (i * blocksY + j) * blocksZ + k.
    BlockLayout(std::vector<int> xs, std::vector<int> ys, const std::vector<int>& owners, int ranks,
                bool periodicX, bool periodicY, std::vector<int> zs = {0, 1}, bool periodicZ = false);
    /// The same blocks with other owners.
    BlockLayout withOwners(const std::vector<int>& owners, int ranks, bool periodicX, bool periodicY,
                           bool periodicZ = false) const {
        return BlockLayout(xs_, ys_, owners, ranks, periodicX, periodicY, zs_, periodicZ);
    }

    int nx() const { return nx_; }
    int ny() const { return ny_; }
    int blocksX() const { return bx_; }
    int blocksY() const { return by_; }
    int nz() const { return nz_; }
    int blocksZ() const { return bz_; }
    int blocks() const { return bx_ * by_ * bz_; }
    /// The first global column of block column i (row of block row j); i = blocksX() gives nx.
    int columnStart(int i) const { return xs_[static_cast<std::size_t>(i)]; }
    int rowStart(int j) const { return ys_[static_cast<std::size_t>(j)]; }
    int layerStart(int k) const { return zs_[static_cast<std::size_t>(k)]; }
    int ranks() const { return static_cast<int>(owned_.size()); }
    int owner(int id) const { return owner_[static_cast<std::size_t>(id)]; }
    /// The block holding global cell (x, y, z) of the domain.
    int blockAt(int x, int y, int z = 0) const {
        return (columnOf_[static_cast<std::size_t>(x)] * by_ + rowOf_[static_cast<std::size_t>(y)]) * bz_ +
               layerOf_[static_cast<std::size_t>(z)];
    }
    /// Where block `id` sits, with the sides the halo fills (a neighbour block or the periodic image).
    BlockFrame frame(int id) const;
    /// The blocks of `rank`, ascending ids.
    const std::vector<int>& owned(int rank) const { return owned_[static_cast<std::size_t>(rank)]; }
    bool periodicX() const { return periodicX_; }
    /// Does the halo wrap y (a periodic y cut into block rows; never on strips)?
    bool periodicY() const { return periodicY_; }
    /// Does the halo wrap axis d?
    bool periodic(int d) const { return d == 0 ? periodicX_ : d == 1 ? periodicY_ : periodicZ_; }
    /// Cells of the domain along axis d.
    int n(int d) const { return d == 0 ? nx_ : d == 1 ? ny_ : nz_; }

private:
    int nx_ = 0, ny_ = 0, nz_ = 1, bx_ = 0, by_ = 0, bz_ = 1;
    bool periodicX_ = false, periodicY_ = false, periodicZ_ = false;
    std::vector<int> xs_, ys_, zs_;               // cuts: bx_ + 1, by_ + 1 and bz_ + 1 entries
    std::vector<int> columnOf_, rowOf_, layerOf_; // global column (row, layer) -> block column (row, layer)
    std::vector<int> owner_;
    std::vector<std::vector<int>> owned_;
};

} // namespace lbdem
