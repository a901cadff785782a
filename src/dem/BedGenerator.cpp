#include "lbdem/dem/BedGenerator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <random>
#include <sstream>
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
    // each bin holds its discs' x, y, r (a check reads no other array; which discs a trial is
    // compared with, and so the bed, is as through an index into the placed discs)
    std::vector<std::vector<std::array<double, 3>>> grid(static_cast<std::size_t>(ncx) * ncy);
    std::vector<ParticleSpec> out;
    out.reserve(static_cast<std::size_t>(q.count));
    // the budget grows with what is placed, not with what is asked: a count the box cannot take
    // is refused after work proportional to the discs it did place
    const long perDisc = q.attemptsPerDisc > 0 ? q.attemptsPerDisc : 50;
    const long base = q.attemptsBase > 0 ? q.attemptsBase : 100000;
    long attempts = 0;
    double area = 0.0;
    while (static_cast<long>(out.size()) < q.count) {
        const double r = 0.5 * (q.dmin + (q.dmax - q.dmin) * unit(rng));
        bool placed = false;
        while (!placed) {
            if (++attempts > base + perDisc * static_cast<long>(out.size())) {
                std::ostringstream m;
                m << std::setprecision(3) << "placed only " << out.size() << " of " << q.count
                  << " discs (they cover " << 100.0 * area / (w * h) << " % of the box) in " << attempts - 1
                  << " attempts, the most it makes (" << base << " + " << perDisc
                  << " per disc placed): the box cannot take them by random placement; enlarge the box, "
                     "lower the count or the diameters";
                throw std::runtime_error(m.str());
            }
            const double x = q.box[0] + r + (w - 2 * r) * unit(rng);
            const double y = q.box[1] + r + (h - 2 * r) * unit(rng);
            const int cx = std::min(ncx - 1, static_cast<int>((x - q.box[0]) / cell));
            const int cy = std::min(ncy - 1, static_cast<int>((y - q.box[1]) / cell));
            // the 3 x 3 bins around it, its own first, then the sides, then the corners: where an
            // overlap is likeliest is looked at first (the answer does not depend on the order)
            static constexpr int kOrder[9][2] = {{0, 0},   {-1, 0}, {1, 0},  {0, -1}, {0, 1},
                                                 {-1, -1}, {-1, 1}, {1, -1}, {1, 1}};
            bool free = true;
            for (int n = 0; n < 9 && free; ++n) {
                const int i = cx + kOrder[n][0], j = cy + kOrder[n][1];
                if (i < 0 || j < 0 || i >= ncx || j >= ncy) continue;
                for (const auto& o : grid[static_cast<std::size_t>(i) * ncy + j])
                    if (std::hypot(o[0] - x, o[1] - y) < o[2] + r) {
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
            grid[static_cast<std::size_t>(cx) * ncy + cy].push_back({x, y, r});
            out.push_back(p);
            area += std::numbers::pi * r * r;
            placed = true;
        }
    }
    return out;
}

} // namespace lbdem::dem
