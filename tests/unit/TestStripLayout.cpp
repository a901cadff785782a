#include <gtest/gtest.h>

#include <stdexcept>

#include "lbdem/decomposition/StripLayout.hpp"

using lbdem::StripLayout;

TEST(StripLayout, UniformStripsCoverAndBalance) {
    for (int ranks = 1; ranks <= 7; ++ranks) {
        const StripLayout l(101, ranks);
        int covered = 0;
        for (int r = 0; r < ranks; ++r) {
            EXPECT_EQ(l.begin(r), covered);
            EXPECT_GE(l.width(r), 101 / ranks);
            EXPECT_LE(l.width(r), 101 / ranks + 1);
            covered = l.end(r);
        }
        EXPECT_EQ(covered, 101);
    }
}

TEST(StripLayout, WeightsMoveTheCuts) {
    std::vector<double> w(100, 1.0);
    for (int x = 0; x < 50; ++x) w[static_cast<std::size_t>(x)] = 3.0; // left half three times dearer
    const StripLayout l(100, 2, w);
    EXPECT_EQ(l.begin(1), 33); // 150 + 50 = 200; half is 100 = 33.3 columns of weight 3
}

TEST(StripLayout, RefusesTooManyRanks) {
    EXPECT_THROW(StripLayout(5, 3), std::invalid_argument);
    EXPECT_NO_THROW(StripLayout(6, 3));
}
