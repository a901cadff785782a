// BlockGraph: METIS partitions of the lattice's block graph and their metrics against strips.
#include <gtest/gtest.h>

#include <set>

#include "lbdem/decomposition/BlockPartition.hpp"

namespace {

TEST(BlockPartition, MetisPartsCoverTheLatticeAndBalanceIt) {
    const lbdem::BlockGraph g(128, 64, 8, 1.0, {}, 0.0); // 16 x 8 blocks, uniform cost
    ASSERT_EQ(g.blocks(), 128);
    for (int parts : {2, 4, 8, 16}) {
        const auto part = g.partition(parts);
        ASSERT_EQ(part.size(), 128u);
        std::set<int> used(part.begin(), part.end());
        EXPECT_EQ(static_cast<int>(used.size()), parts);
        EXPECT_GE(*used.begin(), 0);
        EXPECT_LT(*used.rbegin(), parts);
        const auto m = g.metrics(part, parts);
        EXPECT_LT(m.imbalance, 1.1) << parts << " parts";
        EXPECT_GT(m.haloBytes, 0.0);
    }
    // 16 parts of a 128 x 64 lattice: blocks cut far fewer faces than 15 strip edges of 64 rows
    const auto m = g.metrics(g.partition(16), 16), s = g.strips(16, 2);
    EXPECT_LT(m.haloBytes, 0.7 * s.haloBytes);
    EXPECT_DOUBLE_EQ(s.haloBytes, 2.0 * 15 * 64 * 9 * 8);
    EXPECT_EQ(s.maxNeighbours, 2);
}

TEST(BlockPartition, GrainsWeighTheirBlocksAndColumns) {
    // all grains in the left quarter: uniform strips would be badly off, weighted strips are not
    std::vector<std::pair<double, double>> grains;
    for (int k = 0; k < 400; ++k) grains.emplace_back(k % 32 + 0.5, k / 32 + 0.5);
    const lbdem::BlockGraph g(128, 32, 8, 1.0, grains, 40.0);
    const auto s = g.strips(4, 4);
    EXPECT_TRUE(s.feasible);
    EXPECT_LT(s.imbalance, 1.2);
    const auto m = g.metrics(g.partition(4), 4);
    EXPECT_LT(m.imbalance, 1.2);
    EXPECT_FALSE(g.strips(64, 4).feasible); // 2 columns each: narrower than 4
}

} // namespace
