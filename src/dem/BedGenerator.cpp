#include "lbdem/dem/BedGenerator.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace lbdem::dem {

std::vector<ParticleSpec> randomPacking(const PackingRequest& q) {
    std::mt19937_64 rng(q.seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    // bins at least dmax wide (every possible overlap is in the 3 x 3 around a disc), and no more
    // bins than discs: a tiny diameter in a large box allocates no giant grid
    const double cell = std::max(q.dmax, std::sqrt((q.box[2] - q.box[0]) * (q.box[3] - q.box[1]) /
                                                   static_cast<double>(std::max<long>(1, q.count))));
    const double w = q.box[2] - q.box[0], h = q.box[3] - q.box[1];
    const int ncx = std::max(1, static_cast<int>(w / cell) + 1),
              ncy = std::max(1, static_cast<int>(h / cell) + 1);
    std::vector<std::vector<int>> grid(static_cast<std::size_t>(ncx) * ncy);
    std::vector<ParticleSpec> out;
    out.reserve(static_cast<std::size_t>(q.count));
    const long budget = q.maxAttempts > 0 ? q.maxAttempts : 1000 * q.count;
    long attempts = 0;
    while (static_cast<long>(out.size()) < q.count) {
        const double r = 0.5 * (q.dmin + (q.dmax - q.dmin) * unit(rng));
        bool placed = false;
        while (!placed) {
            if (++attempts > budget)
                throw std::runtime_error("placed only " + std::to_string(out.size()) + " of " +
                                         std::to_string(q.count) + " discs in the box after " +
                                         std::to_string(budget) +
                                         " attempts: enlarge the box or lower the count");
            const double x = q.box[0] + r + (w - 2 * r) * unit(rng);
            const double y = q.box[1] + r + (h - 2 * r) * unit(rng);
            const int cx = std::min(ncx - 1, static_cast<int>((x - q.box[0]) / cell));
            const int cy = std::min(ncy - 1, static_cast<int>((y - q.box[1]) / cell));
            bool free = true;
            for (int i = std::max(0, cx - 1); i <= std::min(ncx - 1, cx + 1) && free; ++i)
                for (int j = std::max(0, cy - 1); j <= std::min(ncy - 1, cy + 1) && free; ++j)
                    for (int k : grid[static_cast<std::size_t>(i) * ncy + j]) {
                        const ParticleSpec& o = out[static_cast<std::size_t>(k)];
                        if (std::hypot(o.x - x, o.y - y) < o.r + r) {
                            free = false;
                            break;
                        }
                    }
            if (!free) continue;
            ParticleSpec p;
            p.id = static_cast<std::int64_t>(out.size());
            p.x = x;
            p.y = y;
            p.r = r;
            grid[static_cast<std::size_t>(cx) * ncy + cy].push_back(static_cast<int>(out.size()));
            out.push_back(p);
            placed = true;
        }
    }
    return out;
}

} // namespace lbdem::dem
