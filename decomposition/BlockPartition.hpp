// BlockPartition: the lattice cut into square blocks of B x B cells and the block graph split into
// N parts by METIS (k-way), the alternative to strips for high rank counts: vertex weight = the
// block's cost (cells x t_cell + the grains whose centre lies in it x t_grain), edge weight = the
// halo bytes a cut between two blocks costs per lattice step (both directions: all nine populations
// of a face cell, as the coupled halo sends; one population through a corner). Pure arithmetic
// and METIS, no MPI: every rank can build the same partition from the same inputs.
//
// For now it compares partitions (tools: lbdem-partition, docs/scaling.md); the solver runs on strips.
#pragma once

#include <string>
#include <vector>

namespace lbdem {

struct PartitionMetrics {
    int parts = 0;
    double imbalance = 0.0;     // largest part cost / mean part cost
    double haloBytes = 0.0;     // per lattice step, all cuts, both directions
    double maxPartHalo = 0.0;   // per lattice step, the part with the most
    int maxNeighbours = 0;      // parts one part exchanges with (strips: 2)
    bool feasible = true;       // strips: every strip at least `minWidth` columns
};

class BlockGraph {
public:
    /// nx x ny cells in blocks of `block` x `block` (the last row and column of blocks may be
    /// smaller); `cellCost` per cell, plus `pointCost` at each point (x, y in cells: the grains).
    BlockGraph(int nx, int ny, int block, double cellCost, const std::vector<std::pair<double, double>>& points,
               double pointCost);

    int blocks() const { return bx_ * by_; }
    /// METIS k-way partition into `parts` (block -> part); throws std::runtime_error if METIS fails.
    std::vector<int> partition(int parts) const;
    PartitionMetrics metrics(const std::vector<int>& part, int parts) const;
    /// Strips of whole columns balanced on the same costs (StripLayout), measured the same way.
    PartitionMetrics strips(int parts, int minWidth) const;

private:
    int nx_, ny_, block_, bx_, by_;
    std::vector<double> cost_;        // per block
    std::vector<double> columnCost_;  // per lattice column (for strips)
    std::vector<int> xadj_, adjncy_;  // CSR block graph (8 neighbours)
    std::vector<double> edgeBytes_;   // per adjncy entry
};

} // namespace lbdem
