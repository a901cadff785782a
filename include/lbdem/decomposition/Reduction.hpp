// Deterministic global reductions: the same sums in the same order at every rank count, so the
// diagnostics in series.csv do not depend on how many strips there are.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lbdem/decomposition/BlockPartition.hpp"
#include "lbdem/lbm/FluidLattice.hpp"

namespace lbdem {

/// The sum of FluidLattice::columnMass over the lattice in global column order, bit for bit, from this rank's
/// blocks (BlockLayout::owned order): each column's nine running sums pass up the block rows in order, one
/// all-reduce per block row (exact: one rank contributes each entry, the others zero).
double blockColumnMass(MPI_Comm comm, const BlockLayout& layout,
                       const std::vector<const FluidLattice<D2Q9>*>& blocks);
/// The chained pass itself: `channels` running sums per global column (sums[c * nx + x]), which
/// `continueBlock(k, sums + x0, nx)` continues over owned block k's rows; the blocks of one block
/// row at a time, from the bottom. Every rank gets the column sums.
std::vector<double>
blockColumnSums(MPI_Comm comm, const BlockLayout& layout, int channels,
                const std::function<void(std::size_t k, double* sums, int stride)>& continueBlock);
double globalMax(MPI_Comm comm, double v);
long globalSumLong(MPI_Comm comm, long v); // exact
/// The lowest rank where v holds (-1: none).
int firstRankWhere(MPI_Comm comm, bool v);
/// `text` of rank `root` on every rank.
std::string broadcastText(MPI_Comm comm, int root, const std::string& text);
/// Sums of per-particle values over all particles (global ids 0..total-1) in id order, the same at
/// every rank count; values[v][k] belongs to particle ids[k]. All ranks get the sums.
std::vector<double> idOrderedSums(MPI_Comm comm, const std::vector<std::int64_t>& ids,
                                  const std::vector<std::vector<double>>& values, long total);

} // namespace lbdem

namespace lbdem {
/// Assembles the row-major [ny][nx] global field on rank 0 from each rank's cells in the global
/// row-major order over its blocks (LatticeBlocks' order; other ranks get an empty vector). For
/// tests and small diagnostics, not for output.
std::vector<double> gatherRowMajor(MPI_Comm comm, const BlockLayout& layout,
                                   const std::vector<double>& local);
} // namespace lbdem
