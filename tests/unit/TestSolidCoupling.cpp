// The incremental solid map: after many small moves, mapped column by column around the particles
// that moved, the map, the links and the link fills equal those of a map built afresh.
#include <gtest/gtest.h>

#include <random>

#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/lbm/D2Q9.hpp"

namespace {

using lbdem::PopulationField;
using lbdem::StripFrame;
using lbdem::coupling::SolidCoupling;
using lbdem::dem::ParticleSpec;
using lbdem::dem::ParticleStore;

constexpr double kDx = 1e-3, kDt = 1e-4;

// A field of smooth, distinct populations, so that every link fill reads and writes its own values.
void fillField(PopulationField& f) {
    for (int i = 0; i < lbdem::d2q9::Q; ++i)
        for (std::size_t c = 0; c < f.cellsWithGhosts(); ++c)
            f.dir(i)[c] = lbdem::d2q9::w[i] * (1.0 + 1e-3 * std::sin(0.37 * static_cast<double>(c) + i));
}

struct Fill {
    std::vector<double> populations;
    std::vector<lbdem::dem::PartialLoad> forces;
};

Fill fillAll(SolidCoupling& c, const PopulationField& base, int nx) {
    PopulationField f(base.nx(), base.ny());
    for (int i = 0; i < lbdem::d2q9::Q; ++i)
        std::copy(base.dir(i), base.dir(i) + base.cellsWithGhosts(), f.dir(i));
    c.fillEarlyColumns(f, 0, nx);
    c.applyLateLinks(f);
    Fill out;
    for (int i = 0; i < lbdem::d2q9::Q; ++i) out.populations.insert(out.populations.end(), f.dir(i), f.dir(i) + f.cellsWithGhosts());
    out.forces = c.forces();
    return out;
}

TEST(SolidCoupling, IncrementalMapEqualsFreshMap) {
    const StripFrame frame{3, 60, 50, false, false};  // a strip with ghost columns on both sides
    PopulationField f(frame.nx, frame.ny);
    fillField(f);
    ParticleStore store;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> ux(0.0, 66.0 * kDx), uy(4 * kDx, 46.0 * kDx), ur(2.0 * kDx, 6.0 * kDx);
    for (int k = 0; k < 25; ++k) {  // overlapping discs, some crossing the strip's edges
        ParticleSpec s;
        s.id = 100 - 3 * k;
        s.x = ux(rng);
        s.y = uy(rng);
        s.r = ur(rng);
        store.addOwned(s);
    }
    for (double tolerance : {0.0, 0.05}) {
        SolidCoupling inc(frame, 0.9, kDx, kDt, tolerance);
        inc.addRing(33 * kDx, 25 * kDx, 24 * kDx);
        inc.remap(store, f, 0);
        std::normal_distribution<double> step(0.0, 0.3 * kDx);
        for (int n = 0; n < 40; ++n) {
            for (int k = 0; k < store.size(); k += 1 + n % 3) {  // a changing subset moves
                store.x[k] += step(rng);
                store.y[k] += step(rng);
            }
            inc.remap(store, f, 0);
        }
        const ParticleStore& kept = store;
        SolidCoupling fresh(frame, 0.9, kDx, kDt, tolerance);
        fresh.addRing(33 * kDx, 25 * kDx, 24 * kDx);
        if (tolerance == 0.0) {
            fresh.remap(kept, f, 0);
            EXPECT_EQ(inc.solid(), fresh.solid());
            EXPECT_EQ(inc.stats().links, fresh.stats().links);
            EXPECT_EQ(inc.stats().solidCells, fresh.stats().solidCells);
            const Fill a = fillAll(inc, f, frame.nx), b = fillAll(fresh, f, frame.nx);
            EXPECT_EQ(a.populations, b.populations);
            ASSERT_EQ(a.forces.size(), b.forces.size());
            for (std::size_t p = 0; p < a.forces.size(); ++p) {
                EXPECT_EQ(a.forces[p].particle, b.forces[p].particle);
                EXPECT_EQ(a.forces[p].column, b.forces[p].column);
                EXPECT_EQ(a.forces[p].fx, b.forces[p].fx);
                EXPECT_EQ(a.forces[p].fy, b.forces[p].fy);
                EXPECT_EQ(a.forces[p].t, b.forces[p].t);
            }
            EXPECT_GT(inc.stats().links, 100);
            EXPECT_LT(inc.stats().fullRemaps, 2);
        } else {
            // with a tolerance fewer columns are re-mapped, and a new layout maps all afresh
            EXPECT_LT(inc.stats().discsMoved, 40L * 25L);
            inc.remap(store, f, 1);
            fresh.remap(store, f, 0);
            EXPECT_EQ(inc.solid(), fresh.solid());
            EXPECT_EQ(inc.stats().links, fresh.stats().links);
            EXPECT_EQ(inc.stats().fullRemaps, 2);
        }
    }
}

}  // namespace
