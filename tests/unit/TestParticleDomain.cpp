// ParticleDomain: owners and near ranks of points on strips and on METIS blocks, against brute force
// over every rectangle (the outer ones unbounded), and peer lists that are symmetric.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "lbdem/decomposition/ParticleDomain.hpp"
#include "lbdem/decomposition/Partitioner.hpp"

namespace {

constexpr double kDx = 0.5;

/// Gap from (x, y) to block `id` of `l`, the blocks on the domain's sides unbounded outwards.
double gapTo(const lbdem::BlockLayout& l, int id, double x, double y) {
    const double inf = std::numeric_limits<double>::infinity();
    const int i = id / l.blocksY(), j = id % l.blocksY();
    const double x0 = i == 0 ? -inf : l.columnStart(i) * kDx,
                 x1 = i + 1 == l.blocksX() ? inf : l.columnStart(i + 1) * kDx;
    const double y0 = j == 0 ? -inf : l.rowStart(j) * kDx,
                 y1 = j + 1 == l.blocksY() ? inf : l.rowStart(j + 1) * kDx;
    return std::hypot(std::max({x0 - x, x - x1, 0.0}), std::max({y0 - y, y - y1, 0.0}));
}

TEST(ParticleDomain, StripsOwnAndGhostAsTheirEdgesSay) {
    const auto strips = lbdem::stripPartitioner(40, 10, 4, false, 2, 0); // [0,10) [10,20) [20,30) [30,40)
    const auto d =
        lbdem::ParticleDomain::blocks(strips->layout(strips->owners({}, {})), kDx); // cells of 0.5 m
    EXPECT_EQ(d.ownerOf(-3.0, 100.0), 0); // outside: the nearest strip
    EXPECT_EQ(d.ownerOf(4.99, 0.0), 0);
    EXPECT_EQ(d.ownerOf(5.0, 0.0), 1); // an edge belongs to the strip to its right
    EXPECT_EQ(d.ownerOf(25.0, -7.0), 3);
    std::vector<int> near;
    d.ranksNear(5.5, 1e3, 1.0, 1, near); // y plays no part on strips
    EXPECT_EQ(near, (std::vector<int>{0}));
    d.ranksNear(7.5, 0.0, 3.0, 1, near);
    EXPECT_EQ(near, (std::vector<int>{0, 2}));
    d.ranksNear(7.5, 0.0, 2.5, 1, near); // exactly the range away: not near
    EXPECT_TRUE(near.empty());
    EXPECT_EQ(d.peers(0, 4.0), (std::vector<int>{1}));
    EXPECT_EQ(d.peers(2, 4.0), (std::vector<int>{1, 3}));
    EXPECT_EQ(d.peers(2, 5.5), (std::vector<int>{0, 1, 3})); // strips of 5 m: the next but one
}

TEST(ParticleDomain, BlocksMatchBruteForce) {
    const auto metis =
        lbdem::metisPartitioner(37, 23, 4, 5, false, false, 0.0); // 10 x 6 blocks, the last smaller
    const lbdem::BlockLayout l = metis->layout(metis->owners(metis->initialWeights({}), {}));
    const auto d = lbdem::ParticleDomain::blocks(l, kDx);
    std::mt19937 gen(3);
    std::uniform_real_distribution<double> ux(-2.0, 37 * kDx + 2.0), uy(-2.0, 23 * kDx + 2.0);
    std::vector<int> near;
    for (int k = 0; k < 2000; ++k) {
        const double x = ux(gen), y = uy(gen), range = 0.3 + 4.0 * (k % 7) / 7.0;
        int best = 0;
        for (int id = 1; id < l.blocks(); ++id)
            if (gapTo(l, id, x, y) < gapTo(l, best, x, y) - 1e-12) best = id;
        const int owner = d.ownerOf(x, y);
        EXPECT_EQ(owner, l.owner(best)) << x << " " << y;
        std::vector<int> want;
        for (int id = 0; id < l.blocks(); ++id)
            if (l.owner(id) != owner && gapTo(l, id, x, y) < range &&
                std::find(want.begin(), want.end(), l.owner(id)) == want.end())
                want.push_back(l.owner(id));
        std::sort(want.begin(), want.end());
        d.ranksNear(x, y, range, owner, near);
        EXPECT_EQ(near, want) << x << " " << y << " range " << range;
    }
    for (double range : {0.1, 2.0, 5.0})
        for (int r = 0; r < l.ranks(); ++r)
            for (int p : d.peers(r, range)) {
                const auto back = d.peers(p, range);
                EXPECT_TRUE(std::find(back.begin(), back.end(), r) != back.end()) << r << " " << p;
            }
}

} // namespace
