// ParticleDomain: who owns a particle and who must see it, for strips and METIS blocks alike. The
// domain is a grid of rectangles (the BlockLayout's blocks: a strip is one full-height block),
// each owned by one rank; the grid's outer edges reach to infinity, so a particle outside
// the domain belongs to the nearest rectangle. Pure arithmetic, no MPI: every rank builds the same.
#pragma once

#include <vector>

#include "lbdem/decomposition/BlockPartition.hpp"

namespace lbdem {

class ParticleDomain {
public:
    static ParticleDomain blocks(const BlockLayout& layout, double dx);

    int ranks() const { return ranks_; }
    /// The rank whose rectangle holds (x, y) (a point on an edge belongs to the upper rectangle).
    int ownerOf(double x, double y) const;
    /// The ranks other than `self` owning a rectangle closer than `range` to (x, y), ascending, in
    /// `out` (kept by the caller: no allocation once it has grown).
    void ranksNear(double x, double y, double range, int self, std::vector<int>& out) const;
    /// The ranks other than `rank` owning a rectangle closer than `range` to one of `rank`'s,
    /// ascending (symmetric: r is a peer of s iff s is one of r).
    std::vector<int> peers(int rank, double range) const;

private:
    ParticleDomain(std::vector<double> xEdges, std::vector<double> yEdges, std::vector<int> owner, int ranks);
    /// Rectangle column (row) holding coordinate v of the edges e.
    static int slot(const std::vector<double>& e, double v);
    /// Lower and upper bound of rectangle column (row) i, the outer ones unbounded.
    static double lower(const std::vector<double>& e, int i);
    static double upper(const std::vector<double>& e, int i);

    std::vector<double> xe_, ye_; // edges in metres: columns + 1, rows + 1
    std::vector<int> owner_;      // by rectangle id = i * rows + j
    int rows_, ranks_;
};

} // namespace lbdem
