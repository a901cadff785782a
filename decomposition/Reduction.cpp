#include "decomposition/Reduction.hpp"

#include <cmath>

namespace lbdem {

double columnOrderedSum(MPI_Comm comm, const StripLayout& layout, const std::vector<double>& local) {
    const int n = layout.ranks();
    std::vector<int> counts(static_cast<std::size_t>(n)), displs(static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r) {
        counts[static_cast<std::size_t>(r)] = layout.width(r);
        displs[static_cast<std::size_t>(r)] = layout.begin(r);
    }
    std::vector<double> all(static_cast<std::size_t>(layout.nx()));
    MPI_Allgatherv(local.data(), static_cast<int>(local.size()), MPI_DOUBLE, all.data(), counts.data(),
                   displs.data(), MPI_DOUBLE, comm);
    double s = 0.0;
    for (double v : all) s += v;
    return s;
}

double globalMax(MPI_Comm comm, double v) {
    // NaN must win: reduce a flag separately so a NaN anywhere is reported
    int bad = std::isnan(v) ? 1 : 0, anyBad = 0;
    MPI_Allreduce(&bad, &anyBad, 1, MPI_INT, MPI_MAX, comm);
    if (anyBad) return std::nan("");
    double out = v;
    MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MAX, comm);
    return out;
}

double globalSum(MPI_Comm comm, double v) {
    double out = v;
    MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_SUM, comm);
    return out;
}

bool allRanks(MPI_Comm comm, bool v) {
    int in = v ? 1 : 0, out = 0;
    MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_MIN, comm);
    return out == 1;
}

}  // namespace lbdem

namespace lbdem {
std::vector<double> gatherRowMajor(MPI_Comm comm, const StripLayout& layout, int ny, const std::vector<double>& local) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    const int n = layout.ranks();
    std::vector<int> counts(static_cast<std::size_t>(n)), displs(static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r) {
        counts[static_cast<std::size_t>(r)] = layout.width(r) * ny;
        displs[static_cast<std::size_t>(r)] = layout.begin(r) * ny;
    }
    std::vector<double> blocks(rank == 0 ? static_cast<std::size_t>(layout.nx()) * ny : 0);
    MPI_Gatherv(local.data(), static_cast<int>(local.size()), MPI_DOUBLE, blocks.data(), counts.data(), displs.data(),
                MPI_DOUBLE, 0, comm);
    if (rank != 0) return {};
    std::vector<double> global(blocks.size());
    for (int r = 0; r < n; ++r) {
        const int w = layout.width(r), x0 = layout.begin(r);
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < w; ++x)
                global[static_cast<std::size_t>(y) * layout.nx() + x0 + x] =
                    blocks[static_cast<std::size_t>(x0) * ny + static_cast<std::size_t>(y) * w + x];
    }
    return global;
}
}  // namespace lbdem
