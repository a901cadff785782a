// The incremental solid map: after many small moves, mapped column by column around the particles
// that moved, the map, the links and the link fills equal those of a map built afresh.
#include <gtest/gtest.h>

#include <array>
#include <map>
#include <random>

#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/lbm/Stencil.hpp"

namespace {

using lbdem::BlockFrame;
using PopulationField = lbdem::PopulationField<lbdem::D2Q9>;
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
    std::vector<lbdem::coupling::PartialLoad> forces;
};

Fill fillAll(SolidCoupling& c, const PopulationField& base, int nx) {
    PopulationField f(base.nx(), base.ny());
    for (int i = 0; i < lbdem::d2q9::Q; ++i)
        std::copy(base.dir(i), base.dir(i) + base.cellsWithGhosts(), f.dir(i));
    c.fillEarlyColumns(f, 0, nx);
    c.applyLateLinks(f);
    Fill out;
    for (int i = 0; i < lbdem::d2q9::Q; ++i)
        out.populations.insert(out.populations.end(), f.dir(i), f.dir(i) + f.cellsWithGhosts());
    out.forces = c.forces();
    return out;
}

// The map after 40 rounds of random moves of a changing subset (large ones and creeping ones that
// mostly keep a circle's cells), with a new layout every 8 rounds
// (the store rebuilt in another order, one particle gone and one new, the others creeping from the
// second build on: a neighbour build; the last round is one) equals a
// map built afresh: solid cells, links, the link fills and the force partials (by particle and
// column: the order of a column's partials is free).
TEST(SolidCoupling, IncrementalMapEqualsFreshMap) {
    const BlockFrame frame{3, 60, 50, false, false}; // a strip with ghost columns on both sides
    PopulationField f(frame.nx, frame.ny);
    fillField(f);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> ux(0.0, 66.0 * kDx), uy(4 * kDx, 46.0 * kDx),
        ur(2.0 * kDx, 6.0 * kDx);
    auto grain = [&](std::int64_t id) {
        ParticleSpec s;
        s.id = id;
        s.x = ux(rng);
        s.y = uy(rng);
        s.r = ur(rng);
        return s;
    };
    for (double tolerance : {0.0, 0.05}) {
        ParticleStore store;
        for (int k = 0; k < 25; ++k) store.addOwned(grain(100 - 3 * k)); // overlapping, some across the edges
        SolidCoupling inc(frame, 0.9, lbdem::UnitConverter(kDx, kDt, 1.0), tolerance);
        inc.addRing(33 * kDx, 25 * kDx, 24 * kDx);
        long layout = 0;
        inc.remap(store, f, layout);
        // moves of 0.3 cells (circles cover other cells) and, every other round, of 0.02 cells (most
        // cover the same cells: only their wall distances change)
        std::normal_distribution<double> step(0.0, 0.3 * kDx), creep(0.0, 0.02 * kDx);
        std::int64_t nextId = 200;
        for (int n = 0; n < 40; ++n) {
            const bool build = n % 8 == 7;
            for (int k = 0; k < store.size() && !build; k += 1 + n % 3) { // a changing subset moves
                store.x[k] += n % 2 ? creep(rng) : step(rng);
                store.y[k] += n % 2 ? creep(rng) : step(rng);
            }
            if (build) { // a new layout: reversed order, the first particle gone, a new one, and
                         // (after the first build) creeping moves across it, as at a neighbour build
                ParticleStore next;
                const bool creepToo = n > 8;
                for (int k = store.size() - 1; k >= 1; --k) {
                    ParticleSpec s;
                    s.id = store.id[k];
                    s.x = store.x[k] + (creepToo ? creep(rng) : 0.0);
                    s.y = store.y[k] + (creepToo ? creep(rng) : 0.0);
                    s.r = store.r[k];
                    next.addOwned(s);
                    next.mapX.back() = store.mapX[k]; // the circle's place travels with the grain
                    next.mapY.back() = store.mapY[k];
                }
                next.addOwned(grain(nextId++));
                store = std::move(next);
                ++layout;
            }
            inc.remap(store, f, layout);
        }
        SolidCoupling fresh(frame, 0.9, lbdem::UnitConverter(kDx, kDt, 1.0), tolerance);
        fresh.addRing(33 * kDx, 25 * kDx, 24 * kDx);
        fresh.remap(store, f, 0);
        EXPECT_EQ(inc.solid(), fresh.solid()) << "tolerance " << tolerance;
        EXPECT_EQ(inc.stats().links, fresh.stats().links);
        EXPECT_EQ(inc.stats().solidCells, fresh.stats().solidCells);
        const Fill a = fillAll(inc, f, frame.nx), b = fillAll(fresh, f, frame.nx);
        EXPECT_EQ(a.populations, b.populations);
        auto byKey = [](const std::vector<lbdem::coupling::PartialLoad>& v) {
            std::map<std::pair<std::int64_t, int>, std::array<double, 3>> m;
            for (const auto& q : v) m[{q.particle, q.column}] = {q.fx, q.fy, q.t};
            return m;
        };
        ASSERT_EQ(a.forces.size(), b.forces.size());
        EXPECT_EQ(byKey(a.forces), byKey(b.forces));
        EXPECT_GT(inc.stats().links, 100);
        EXPECT_EQ(inc.stats().fullRemaps, 1); // the first map only: new layouts are carried over
        if (tolerance > 0.0) {
            EXPECT_LT(inc.stats().discsMoved, 40L * 25L);
        }
        EXPECT_GT(inc.stats().distancesOnly, 10) << "the same-cells path was not exercised";
        EXPECT_LT(inc.stats().distancesOnly, inc.stats().discsMoved);
    }
}

} // namespace

namespace {

// The populations of global cell (x, y), the same on a strip and on every block that holds it.
double population(int i, int x, int y) {
    return lbdem::d2q9::w[i] *
           (1.0 + 1e-3 * std::sin(0.37 * x + 0.11 * y + i) + 1e-4 * std::cos(0.05 * x * y));
}

void fillGlobal(PopulationField& f, const BlockFrame& fr) {
    for (int i = 0; i < lbdem::d2q9::Q; ++i)
        for (int x = -1; x <= fr.nx; ++x)
            for (int y = -1; y <= fr.ny; ++y) f.at(i, x, y) = population(i, fr.x0 + x, fr.y0 + y);
}

} // namespace

// A lattice cut into blocks: each block's map (its ghost cells included) is the strip's, and each
// (particle, column) load, whole from one block or summed from the split blocks' link terms in row
// order, is the strip's bit for bit.
TEST(SolidCoupling, BlocksCutAStripLikeItsColumns) {
    constexpr int NX = 40, NY = 36, B = 7;
    const BlockFrame strip{0, NX, NY, true, true};
    ParticleStore store;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> ux(3 * kDx, 37.0 * kDx), uy(0.5 * kDx, 35.5 * kDx),
        ur(1.5 * kDx, 5.0 * kDx);
    for (int k = 0; k < 30; ++k) {
        ParticleSpec s;
        s.id = k;
        s.x = ux(rng);
        s.y = uy(rng);
        s.r = ur(rng);
        s.vx = 0.01 * k;
        s.w = 0.3;
        store.addOwned(s);
    }
    PopulationField fs(NX, NY);
    fillGlobal(fs, strip);
    SolidCoupling cs(strip, 0.8, lbdem::UnitConverter(kDx, kDt, 1.0), 0.0);
    cs.remap(store, fs, 0);
    cs.fillColumns(fs, 0, strip.nx);
    std::map<std::pair<std::int64_t, int>, std::array<double, 3>> want;
    for (const auto& p : cs.forces())
        if (p.particle >= 0) want[{p.particle, p.column}] = {p.fx, p.fy, p.t};
    // the blocks' pieces, by (particle, column) and first row
    std::map<std::pair<std::int64_t, int>, std::map<int, std::vector<lbdem::coupling::LinkLoad>>> pieces;
    std::map<std::pair<std::int64_t, int>, std::array<double, 3>> whole;
    int splits = 0, ghostSolid = 0;
    for (int x0 = 0; x0 < NX; x0 += B)
        for (int y0 = 0; y0 < NY; y0 += B) {
            BlockFrame fr{x0, std::min(B, NX - x0), std::min(B, NY - y0), x0 == 0, x0 + B >= NX};
            fr.y0 = y0;
            fr.haloBelow = y0 > 0;
            fr.haloAbove = y0 + B < NY;
            PopulationField fb(fr.nx, fr.ny);
            fillGlobal(fb, fr);
            SolidCoupling cb(fr, 0.8, lbdem::UnitConverter(kDx, kDt, 1.0), 0.0, NY);
            cb.remap(store, fb, 0);
            cb.fillColumns(fb, 0, fr.nx);
            for (int x = -1; x <= fr.nx; ++x)
                for (int y = -1; y <= fr.ny; ++y) {
                    const int gy = y0 + y;
                    if (gy < 0 || gy >= NY) continue;
                    const bool sb = cb.solid()[static_cast<std::size_t>(fb.index(x, y))] >= 0;
                    const bool ss = cs.solid()[static_cast<std::size_t>(fs.index(x0 + x, gy))] >= 0;
                    ASSERT_EQ(sb, ss) << "block (" << x0 << ", " << y0 << ") cell (" << x << ", " << y << ")";
                    ghostSolid += sb && (x < 0 || x >= fr.nx || y < 0 || y >= fr.ny);
                }
            for (std::size_t k = 0; k < cb.forces().size(); ++k) {
                const auto& p = cb.forces()[k];
                if (p.particle < 0) continue;
                if (!cb.split()[k]) {
                    ASSERT_TRUE(whole.insert({{p.particle, p.column}, {p.fx, p.fy, p.t}}).second);
                    continue;
                }
                ++splits;
                const auto* t = cb.linkLoads().data() + cb.splitFirst()[k];
                pieces[{p.particle, p.column}][y0].assign(t, t + cb.splitCount()[k]);
            }
        }
    EXPECT_GT(splits, 20);
    EXPECT_GT(ghostSolid, 50);
    std::size_t matched = 0;
    for (const auto& [key, v] : want) {
        std::array<double, 3> got{0.0, 0.0, 0.0};
        if (auto it = whole.find(key); it != whole.end()) {
            got = it->second;
            EXPECT_EQ(pieces.count(key), 0u);
        } else {
            ASSERT_EQ(pieces.count(key), 1u) << "particle " << key.first << " column " << key.second;
            for (const auto& [row, terms] : pieces[key])
                for (const auto& t : terms) {
                    got[0] += t.fx;
                    got[1] += t.fy;
                    got[2] += t.t;
                }
        }
        EXPECT_EQ(got, v) << "particle " << key.first << " column " << key.second;
        ++matched;
    }
    EXPECT_EQ(matched, whole.size() + pieces.size());
}
