// Deterministic global reductions: the same sums in the same order at every rank count, so the
// diagnostics in series.csv do not depend on how many strips there are.
#pragma once

#include <mpi.h>

#include <vector>

#include "decomposition/StripLayout.hpp"

namespace lbdem {

/// Sum over all global columns of per-column values, added in global column order (all ranks get it).
double columnOrderedSum(MPI_Comm comm, const StripLayout& layout, const std::vector<double>& localColumns);
double globalMax(MPI_Comm comm, double v);
double globalSum(MPI_Comm comm, double v);  // order-dependent in the last bits: timings only
bool allRanks(MPI_Comm comm, bool v);

}  // namespace lbdem

namespace lbdem {
/// Assembles a row-major [ny][nx] global field on rank 0 from each rank's [ny][width] block
/// (other ranks get an empty vector). For tests and small diagnostics, not for output.
std::vector<double> gatherRowMajor(MPI_Comm comm, const StripLayout& layout, int ny, const std::vector<double>& local);
}  // namespace lbdem
