#include "lbdem/decomposition/Reduction.hpp"

#include <algorithm>
#include <cmath>

namespace lbdem {

std::vector<double>
blockColumnSums(MPI_Comm comm, const BlockLayout& layout, int channels,
                const std::function<void(std::size_t k, double* sums, int stride)>& continueBlock) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    const int nx = layout.nx();
    const std::size_t n = static_cast<std::size_t>(channels) * static_cast<std::size_t>(nx);
    std::vector<double> sums(n, 0.0), mine(n);
    const std::vector<int>& ids = layout.owned(rank);
    for (int row = 0; row < layout.blocksY(); ++row) {
        std::fill(mine.begin(), mine.end(), 0.0);
        for (std::size_t k = 0; k < ids.size(); ++k) {
            if (ids[k] % layout.blocksY() != row) continue;
            const BlockFrame f = layout.frame(ids[k]);
            for (int c = 0; c < channels; ++c)
                std::copy_n(sums.begin() + c * nx + f.x0, f.nx, mine.begin() + c * nx + f.x0);
            continueBlock(k, mine.data() + f.x0, nx);
        }
        MPI_Allreduce(mine.data(), sums.data(), static_cast<int>(n), MPI_DOUBLE, MPI_SUM, comm);
    }
    return sums;
}

double blockColumnMass(MPI_Comm comm, const BlockLayout& layout,
                       const std::vector<const FluidLattice<D2Q9>*>& blocks) {
    const int nx = layout.nx();
    const std::vector<double> sums =
        blockColumnSums(comm, layout, d2q9::Q, [&](std::size_t k, double* s, int stride) {
            blocks[k]->continueColumnSums(s, stride);
        });
    double s = 0.0;
    for (int x = 0; x < nx; ++x) {
        double m = 0.0;
        for (int i = 0; i < d2q9::Q; ++i) m += sums[static_cast<std::size_t>(i) * nx + x];
        s += m;
    }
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

} // namespace lbdem

namespace lbdem {
std::vector<double> gatherRowMajor(MPI_Comm comm, const BlockLayout& layout,
                                   const std::vector<double>& local) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    const int n = layout.ranks();
    // each rank's cells in the global row-major order over its blocks: rows by global y, then x0
    struct Run {
        int y, x0, w;
    };
    auto runs = [&](int r) {
        std::vector<Run> out;
        for (int id : layout.owned(r)) {
            const BlockFrame f = layout.frame(id);
            for (int y = 0; y < f.ny; ++y) out.push_back({f.y0 + y, f.x0, f.nx});
        }
        std::sort(out.begin(), out.end(),
                  [](const Run& a, const Run& b) { return a.y != b.y ? a.y < b.y : a.x0 < b.x0; });
        return out;
    };
    std::vector<int> counts(static_cast<std::size_t>(n)), displs(static_cast<std::size_t>(n));
    int total = 0;
    for (int r = 0; r < n; ++r) {
        int c = 0;
        for (int id : layout.owned(r)) c += layout.frame(id).nx * layout.frame(id).ny;
        counts[static_cast<std::size_t>(r)] = c;
        displs[static_cast<std::size_t>(r)] = total;
        total += c;
    }
    std::vector<double> all(rank == 0 ? static_cast<std::size_t>(total) : 0);
    MPI_Gatherv(local.data(), static_cast<int>(local.size()), MPI_DOUBLE, all.data(), counts.data(),
                displs.data(), MPI_DOUBLE, 0, comm);
    if (rank != 0) return {};
    std::vector<double> global(static_cast<std::size_t>(layout.nx()) * static_cast<std::size_t>(layout.ny()));
    for (int r = 0; r < n; ++r) {
        std::size_t k = static_cast<std::size_t>(displs[static_cast<std::size_t>(r)]);
        for (const Run& run : runs(r))
            for (int x = 0; x < run.w; ++x)
                global[static_cast<std::size_t>(run.y) * static_cast<std::size_t>(layout.nx()) +
                       static_cast<std::size_t>(run.x0 + x)] = all[k++];
    }
    return global;
}
} // namespace lbdem

namespace lbdem {

std::vector<double> idOrderedSums(MPI_Comm comm, const std::vector<std::int64_t>& ids,
                                  const std::vector<std::vector<double>>& values, long total) {
    const std::size_t nv = values.size();
    std::vector<double> local(static_cast<std::size_t>(total) * nv, 0.0), all(local.size(), 0.0);
    for (std::size_t k = 0; k < ids.size(); ++k)
        for (std::size_t v = 0; v < nv; ++v) local[static_cast<std::size_t>(ids[k]) * nv + v] = values[v][k];
    // every row is non-zero on one rank only: the sum over ranks is exact, whatever its order
    MPI_Allreduce(local.data(), all.data(), static_cast<int>(all.size()), MPI_DOUBLE, MPI_SUM, comm);
    std::vector<double> sums(nv, 0.0);
    for (long i = 0; i < total; ++i)
        for (std::size_t v = 0; v < nv; ++v) sums[v] += all[static_cast<std::size_t>(i) * nv + v];
    return sums;
}

long globalSumLong(MPI_Comm comm, long v) {
    long out = 0;
    MPI_Allreduce(&v, &out, 1, MPI_LONG, MPI_SUM, comm);
    return out;
}

} // namespace lbdem

namespace lbdem {

int firstRankWhere(MPI_Comm comm, bool v) {
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    int in = v ? rank : size, out = size;
    MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_MIN, comm);
    return out < size ? out : -1;
}

std::string broadcastText(MPI_Comm comm, int root, const std::string& text) {
    int n = static_cast<int>(text.size());
    MPI_Bcast(&n, 1, MPI_INT, root, comm);
    std::string out = text;
    out.resize(static_cast<std::size_t>(n));
    MPI_Bcast(out.data(), n, MPI_CHAR, root, comm);
    return out;
}

} // namespace lbdem
