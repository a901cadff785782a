// Partitioner: the one interface over the ways the lattice is cut among the ranks. The lattice is a
// grid of units, rectangles with a weight each (the load balance's costs); a partitioner turns the
// units' weights into an owner per unit, and the BlockLayout follows from the owners. Two today:
//  - strips (the 1-D partitioner): a unit is one lattice column; the owners are contiguous runs of
//    columns balanced on the weights (StripLayout), and a rank's run is one full-height frame;
//  - METIS (the graph partitioner): a unit is a square block of decomposition.block cells, the block
//    graph is split by METIS k-way (BlockGraph), and every unit is a frame of its own.
// Slabs and 3D blocks are two more of the same kind. Pure arithmetic (and METIS), no MPI: every rank
// makes the same owners from the same inputs. Not in any hot loop: made once, asked at set-up and at
// the balance checks.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lbdem/decomposition/BlockPartition.hpp"

namespace lbdem {

class Partitioner {
public:
    virtual ~Partitioner() = default;

    /// run.json's "decomposition": "strips" or "metis".
    virtual std::string kind() const = 0;
    /// The weights of the first partition, from the grains' centres (in cells): strips are uniform
    /// (empty: every column alike); METIS blocks weigh their cells plus a grain cost per grain.
    virtual std::vector<double>
    initialWeights(const std::vector<std::pair<double, double>>& grains) const = 0;
    /// The owner of every unit for these weights (empty: uniform) and the ranks' shares of the total
    /// work (their measured speeds; empty: equal). Throws std::invalid_argument when the lattice
    /// cannot be cut so (too few columns or blocks for the ranks).
    virtual std::vector<int> owners(const std::vector<double>& weights,
                                    const std::vector<double>& shares) const = 0;
    /// The decomposition these owners make.
    virtual BlockLayout layout(const std::vector<int>& owners) const = 0;
    /// Is every unit a frame of its own, whose boundary passes and copies cost apart from its cells
    /// (METIS blocks), or are a rank's units one frame (a strip)? The balance charges a per-frame
    /// cost only in the first case.
    virtual bool unitsAreFrames() const = 0;
    /// What `layout` is, for the log: "strips [0,40) [40,80)", "METIS blocks of 64 x 64 cells: ...".
    virtual std::string describe(const BlockLayout& layout) const = 0;
    /// run.json's fields on `layout` after "decomposition": name and JSON text, in order.
    virtual std::vector<std::pair<std::string, std::string>> record(const BlockLayout& layout) const = 0;
    /// The narrowest part in columns and its rank, where a part must hold the particles' ghost range
    /// (strips); 0 where the parts' width does not matter (METIS: ghosts go to every rank within the
    /// range, however many blocks away; tests/mpi/metis.py runs blocks narrower than the range).
    virtual int narrowestPart(const BlockLayout& layout, int& rank) const = 0;

    /// The units: a grid of rectangles (unit id = i * rows + j, as BlockLayout's block ids).
    int units() const { return grid_.blocks(); }
    /// The unit holding global cell (x, y).
    int unitAt(int x, int y) const { return grid_.blockAt(x, y); }
    /// The owner of every unit in `layout` (as owners() gave them).
    std::vector<int> ownersIn(const BlockLayout& layout) const;
    int ranks() const { return ranks_; }

protected:
    Partitioner(std::vector<int> xs, std::vector<int> ys, int ranks, std::vector<int> zs = {0, 1});
    /// The units as blocks of one owner (their cuts and lookups: BlockLayout's own).
    const BlockLayout& grid() const { return grid_; }

private:
    BlockLayout grid_;
    int ranks_;
};

/// Strips of at least `minWidth` columns; where they are balanced on measured weights, at least
/// `weightedMinWidth` (the particles' ghost range: a strip balanced narrower than its neighbours'
/// reach would be refused at the restart on it). With `nz` > 1 layers: slabs across x, each the
/// whole y-z extent.
std::unique_ptr<Partitioner> stripPartitioner(int nx, int ny, int ranks, bool periodicX, int minWidth,
                                              int weightedMinWidth, int nz = 1);
/// METIS blocks of `block` x `block` cells (the last row and column of blocks may be smaller),
/// weighted at first by their cells plus `grainCost` per grain.
/// With `nz` > 1 layers: cubes of `block` cells cut in three axes (the halo wraps z where `periodicZ`).
std::unique_ptr<Partitioner> metisPartitioner(int nx, int ny, int block, int ranks, bool periodicX,
                                              bool periodicY, double grainCost, int nz = 1,
                                              bool periodicZ = false);

} // namespace lbdem
