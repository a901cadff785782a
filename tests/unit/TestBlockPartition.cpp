// BlockGraph: METIS partitions of the lattice's block graph and their metrics against strips.
#include <gtest/gtest.h>

#include <set>

#include "lbdem/decomposition/BlockPartition.hpp"
#include "lbdem/decomposition/Partitioner.hpp"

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

// The two partitioners through the one interface: strips are runs of columns in rank order, balanced
// on the weights; METIS blocks weigh their cells and grains at first; the owners a layout holds are
// the owners it was made from; a rebalance's weights move the cuts.
TEST(Partitioner, StripsAndMetisBlocksThroughOneInterface) {
    const auto strips = lbdem::stripPartitioner(40, 10, 4, false, 2, 6);
    EXPECT_EQ(strips->units(), 40);
    EXPECT_TRUE(strips->initialWeights({{3.0, 4.0}}).empty()); // uniform columns
    const std::vector<int> even = strips->owners({}, {});
    const lbdem::BlockLayout ls = strips->layout(even);
    ASSERT_EQ(ls.blocks(), 4);
    EXPECT_EQ(ls.blocksY(), 1);
    for (int r = 0; r < 4; ++r) {
        EXPECT_EQ(ls.columnStart(r), 10 * r);
        EXPECT_EQ(ls.owned(r), std::vector<int>{r});
    }
    EXPECT_EQ(strips->ownersIn(ls), even);
    int rank = -1;
    EXPECT_EQ(strips->narrowestPart(ls, rank), 10);
    // the left half twice as dear: the cuts move left, and no strip is narrower than 6 columns
    std::vector<double> w(40, 1.0);
    for (int x = 0; x < 20; ++x) w[static_cast<std::size_t>(x)] = 2.0;
    const lbdem::BlockLayout lw = strips->layout(strips->owners(w, {}));
    EXPECT_LT(lw.columnStart(2), 20);
    EXPECT_GE(strips->narrowestPart(lw, rank), 6);
    EXPECT_THROW(strips->layout(std::vector<int>(40, 1)), std::logic_error); // not one run a rank

    const auto metis = lbdem::metisPartitioner(37, 23, 8, 3, false, true, 100.0); // 5 x 3 blocks
    EXPECT_EQ(metis->units(), 15);
    EXPECT_EQ(metis->unitAt(36, 22), 14);
    const std::vector<double> w0 = metis->initialWeights({{1.0, 1.0}, {2.0, 2.0}});
    EXPECT_DOUBLE_EQ(w0[0], 64.0 + 200.0); // 8 x 8 cells and two grains
    EXPECT_DOUBLE_EQ(w0[14], 5.0 * 7.0);   // the corner block, smaller
    const std::vector<int> o = metis->owners(w0, {});
    const lbdem::BlockLayout lm = metis->layout(o);
    EXPECT_EQ(lm.blocks(), 15);
    EXPECT_TRUE(lm.periodicY());
    EXPECT_EQ(metis->ownersIn(lm), o);
    EXPECT_EQ(metis->narrowestPart(lm, rank), 0); // the parts' width does not matter on blocks
    EXPECT_THROW(lbdem::metisPartitioner(16, 16, 8, 5, false, false, 0.0), std::invalid_argument); // 4 blocks
}

} // namespace
