// Small physics pieces against hand computations or brute force: the unit converter's round trips
// and tau, the erosion flag's kinetic-energy threshold, the cap of the rolling moment (the law alone
// and through the pair kernel), the linked-cell pair build against an O(N^2) search (owned and ghost
// particles, history carried over a rebuild), and every Bouzidi link fill and the momentum exchange
// of one moving, spinning disc against the formulas of docs/coupling.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "DemTestSupport.hpp"
#include "lbdem/core/Units.hpp"
#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/dem/ParticleSystem.hpp"
#include "lbdem/lbm/Stencil.hpp"

using namespace lbdem::dem;

namespace {
using namespace lbdem::dem::testing;

} // namespace

// ---------------------------------------------------------------------------------------------
// UnitConverter

TEST(PiecesUnits, RoundTripsAndHandValues) {
    const double dx = 2.5e-4, dt = 1.0e-5, rho = 998.0;
    const lbdem::UnitConverter u(dx, dt, rho);
    EXPECT_DOUBLE_EQ(u.latticeSpeed(), 25.0); // dx / dt, m/s
    for (double v : {-3.7, 0.0, 1e-3, 0.42}) {
        EXPECT_NEAR(u.velocityToSI(u.velocityToLattice(v)), v, 1e-15 * std::max(1.0, std::abs(v)));
        EXPECT_NEAR(u.velocityToLattice(v), v / 25.0, 1e-17);
        EXPECT_NEAR(u.velocityToLattice(u.velocityToSI(v)), v, 1e-15 * std::max(1.0, std::abs(v)));
    }
    // a length of n cells is n dx; a time of n steps n dt: the converter's velocity is their ratio
    EXPECT_NEAR(u.velocityToSI(1.0), (7.0 * dx) / (7.0 * dt), 1e-12);
    // acceleration: a_lb = a dt^2 / dx (9.81 m/s^2 -> 3.924e-6)
    EXPECT_NEAR(u.accelerationToLattice(9.81), 9.81 * 1e-10 / 2.5e-4, 1e-20);
    EXPECT_NEAR(u.accelerationToLattice(9.81), 3.924e-6, 1e-18);
    // F = m a per cell: lattice force a_lb on a cell of lattice mass 1 is cellMass(1) a in SI
    EXPECT_NEAR(u.forceToSI(u.accelerationToLattice(9.81)), u.cellMass(1.0) * 9.81, 1e-12 * 9.81 * 6.2375e-5);
    EXPECT_NEAR(u.cellMass(1.0), 998.0 * 6.25e-8, 1e-18);
    // viscosity and tau by hand: nu = 1e-6 m^2/s -> nu_lb = 1e-6 * 1e-5 / 6.25e-8 = 1.6e-4
    EXPECT_NEAR(u.viscosityToLattice(1e-6), 1.6e-4, 1e-18);
    for (double nu : {1e-6, 1e-5, 3.3e-4}) {
        EXPECT_NEAR(u.tauFor(nu), 3.0 * nu * dt / (dx * dx) + 0.5, 1e-14) << "nu = " << nu;
        EXPECT_NEAR((u.tauFor(nu) - 0.5) / 3.0 * dx * dx / dt, nu, 1e-15); // nu_lb = (tau - 1/2)/3 back
    }
    EXPECT_NEAR(u.tauFor(1e-6), 0.50048, 1e-14);
    // pressure: p = c_s^2 (rho_lb - 1) rho c^2 and back
    EXPECT_NEAR(u.latticeDensityToPressure(1.003), 0.003 / 3.0 * 998.0 * 625.0, 1e-9);
    for (double p : {-120.0, 0.0, 1.5, 2.0e4})
        EXPECT_NEAR(u.latticeDensityToPressure(u.pressureToLatticeDensity(p)), p,
                    1e-14 * 998.0 * 625.0); // rounding of rho_lb = 1 + 3 p / (rho c^2)
    EXPECT_DOUBLE_EQ(u.densityToSI(1.02), 1.02 * 998.0);
}

// ---------------------------------------------------------------------------------------------
// Erosion flag: K = m v^2 / 2 + I w^2 / 2 (per metre, m = rho pi r^2, I = m r^2 / 2) > threshold

namespace {
/// One free disc, no walls, no gravity, no load: one kick leaves its velocity as it was; returns
/// whether it is flagged eroded.
bool erodedAfterKick(double vx, double vy, double w, double threshold) {
    LawParams p;
    ParticleSystem s = makeSystem(p, 1e-6, noWalls(), {0.0, 0.0}, threshold);
    s.store().addOwned({0, 0.0, 0.0, kR, Motion::Free, vx, vy, w});
    start(s);
    s.kick(1e-6);
    EXPECT_EQ(s.store().vx[0], vx);
    EXPECT_EQ(s.store().w[0], w);
    return s.store().eroded[0] != 0;
}
double handEnergy(double vx, double vy, double w) {
    const double m = discMass(kR), inertia = 0.5 * m * kR * kR;
    return 0.5 * m * (vx * vx + vy * vy) + 0.5 * inertia * w * w;
}
} // namespace

TEST(PiecesErosion, FlaggedJustAboveTheKineticEnergyThreshold) {
    // translation alone, rotation alone, both: the threshold a hair either side of the hand energy
    struct Case {
        double vx, vy, w;
    };
    for (const Case c : {Case{0.08, -0.05, 0.0}, Case{0.0, 0.0, 120.0}, Case{-0.03, 0.04, -75.0}}) {
        const double k = handEnergy(c.vx, c.vy, c.w);
        ASSERT_GT(k, 1e-7);
        EXPECT_TRUE(erodedAfterKick(c.vx, c.vy, c.w, k * (1.0 - 1e-9))) << "K = " << k;
        EXPECT_FALSE(erodedAfterKick(c.vx, c.vy, c.w, k * (1.0 + 1e-9))) << "K = " << k;
    }
    // the store's energy is the hand one (I = m r^2 / 2, not m r^2 or 2/5 m r^2)
    ParticleStore st(kRho);
    st.addOwned({0, 0.0, 0.0, kR, Motion::Free, -0.03, 0.04, -75.0});
    EXPECT_NEAR(st.kineticEnergy(0), handEnergy(-0.03, 0.04, -75.0), 1e-15 * handEnergy(-0.03, 0.04, -75.0));
    // default threshold 2e-5 J/m: a 1.5 mm grain of 2230 kg/m^3 (m = 0.01576 kg/m) needs 0.0504 m/s
    const double vCrit = std::sqrt(2.0 * 2e-5 / discMass(kR));
    EXPECT_NEAR(vCrit, 0.05038, 1e-4);
    EXPECT_FALSE(erodedAfterKick(0.99 * vCrit, 0.0, 0.0, 2e-5));
    EXPECT_TRUE(erodedAfterKick(1.01 * vCrit, 0.0, 0.0, 2e-5));
}

TEST(PiecesErosion, FlagIsForGood) {
    LawParams p;
    const double k = handEnergy(0.1, 0.0, 0.0);
    ParticleSystem s = makeSystem(p, 1e-6, noWalls(), {0.0, 0.0}, 0.5 * k);
    s.store().addOwned({0, 0.0, 0.0, kR, Motion::Free, 0.1, 0.0, 0.0});
    start(s);
    s.kick(1e-6);
    EXPECT_EQ(s.store().eroded[0], 1);
    s.store().vx[0] = 0.0; // at rest again: still eroded (docs/dem.md: "for good")
    s.kick(1e-6);
    EXPECT_EQ(s.store().eroded[0], 1);
}

// ---------------------------------------------------------------------------------------------
// Rolling moment: spring k_r = k_omega r_eff^2 = kRollRatio k_n r_eff^2 on theta, cap mu_omega r_eff |fn|

TEST(PiecesRolling, SpringBelowTheCapAndCappedAbove) {
    LawParams p;
    p.kn = kKn;
    p.kRollRatio = 0.1;
    p.muRoll = 0.1;
    p.dt = 1e-5;
    ContactKinematics k{};
    k.rEff = 0.75e-3;
    const double kr = 0.1 * kKn * 0.75e-3 * 0.75e-3; // 6.1875e-3 N m / rad
    const double fn = 2.0;                           // N/m
    const double cap = 0.1 * 0.75e-3 * 2.0;          // 1.5e-4 N m/m
    EXPECT_NEAR(kr, 6.1875e-3, 1e-15);
    // below: theta = wRel dt = 1e-2 rad, m = -kr theta = -6.1875e-5 (|m| < cap)
    {
        k.wRel = 1000.0;
        double theta = 0.0;
        const double m = rollingMoment(p, k, fn, theta);
        EXPECT_NEAR(theta, 1e-2, 1e-17);
        EXPECT_NEAR(m, -6.1875e-5, 1e-17);
        // a second step adds to the spring: theta = 2e-2, m = -1.2375e-4, still below the cap
        const double m2 = rollingMoment(p, k, fn, theta);
        EXPECT_NEAR(theta, 2e-2, 1e-17);
        EXPECT_NEAR(m2, -1.2375e-4, 1e-17);
        // a third would give -1.856e-4 > cap: slips at the cap, spring rescaled to cap / kr
        const double m3 = rollingMoment(p, k, fn, theta);
        EXPECT_NEAR(m3, -cap, 1e-17);
        EXPECT_NEAR(theta, cap / kr, 1e-15);
    }
    // far above, either sign of the rotation and of fn (a tensile bond caps with |fn|)
    for (double sign : {1.0, -1.0})
        for (double f : {fn, -fn}) {
            k.wRel = sign * 1e4; // theta = 0.1 rad: kr theta = 6.2e-4, 4 times the cap
            double theta = 0.0;
            const double m = rollingMoment(p, k, f, theta);
            EXPECT_NEAR(m, -sign * cap, 1e-17) << "sign " << sign << " fn " << f;
            EXPECT_NEAR(theta, sign * cap / kr, 1e-15);
        }
    // exactly at the cap (to rounding) the spring value is kept
    {
        k.wRel = (cap / kr) / p.dt * (1.0 - 1e-9);
        double theta = 0.0;
        const double m = rollingMoment(p, k, fn, theta);
        EXPECT_NEAR(m, -cap * (1.0 - 1e-9), 1e-18);
    }
    // mu_omega = 0 (free rolling): no moment and no stored rotation; zero stiffness: no moment
    // (the rotation still accumulates, but stores no energy)
    {
        LawParams z = p;
        z.muRoll = 0.0;
        k.wRel = 100.0;
        double theta = 0.0;
        EXPECT_EQ(rollingMoment(z, k, fn, theta), 0.0);
        EXPECT_EQ(theta, 0.0);
        z = p;
        z.kRollRatio = 0.0;
        theta = 0.0;
        EXPECT_EQ(rollingMoment(z, k, fn, theta), 0.0);
        EXPECT_NEAR(theta, 1e-3, 1e-18);
    }
}

TEST(PiecesRolling, PairKernelCapsAtMuRollTimesREffTimesNormalForce) {
    // two equal discs pressed together (overlap delta) spinning in opposite senses: no sliding at
    // the contact point (v_t = 0), relative rotation w_lo - w_hi = 2 w; r_eff = r / 2, f_n = k_n delta
    const double delta = 2e-6, dt = 1e-5;
    for (double w : {1.0, 1000.0}) {
        LawParams p;
        p.kRollRatio = 0.1;
        p.muRoll = 0.1;
        ParticleSystem s = makeSystem(p, dt);
        const double x1 = 2.0 * kR - delta;
        s.store().addOwned({0, 0.0, 0.0, kR, Motion::Free, 0.0, 0.0, w});
        s.store().addOwned({1, x1, 0.0, kR, Motion::Free, 0.0, 0.0, -w});
        s.buildPairs();
        s.setIncoming({});
        ASSERT_EQ(s.pairs().size(), 1u);
        s.computePairForces(0.0);
        const double rEff = 0.5 * kR, fn = kKn * (2.0 * kR - x1);
        const double kr = 0.1 * kKn * rEff * rEff, cap = 0.1 * rEff * fn;
        const double spring = -kr * 2.0 * w * dt;
        const double want = std::abs(spring) < cap ? spring : -cap;
        if (w == 1.0)
            EXPECT_LT(std::abs(spring), 0.5 * cap);
        else
            EXPECT_GT(std::abs(spring), 2.0 * cap);
        const double* lo = s.contribution(0);
        const double* hi = s.contribution(1);
        EXPECT_NEAR(lo[0], -fn, 1e-9 * fn); // repulsion on the lower (left) body, no shear
        EXPECT_NEAR(lo[1], 0.0, 1e-12 * fn);
        EXPECT_NEAR(lo[2], want, 1e-9 * std::abs(want)) << "w = " << w;
        EXPECT_NEAR(hi[2], -want, 1e-9 * std::abs(want)) << "w = " << w;
        const double theta = std::abs(spring) < cap ? 2.0 * w * dt : cap / kr;
        EXPECT_NEAR(s.pairs()[0].h.theta, theta, 1e-9 * theta);
    }
}

// ---------------------------------------------------------------------------------------------
// Pair build against brute force

namespace {
using Key = std::pair<std::int64_t, std::int64_t>;

/// The pairs this rank owns by the rule of ParticleSystem.hpp, by brute force over all local pairs.
std::set<Key> bruteForcePairs(const ParticleStore& s, double skin, int rank) {
    std::set<Key> out;
    for (int i = 0; i < s.size(); ++i)
        for (int j = i + 1; j < s.size(); ++j) {
            const bool oi = i < s.owned(), oj = j < s.owned();
            if (!oi && !oj) continue;
            const int ri = oi ? rank : s.rank[i], rj = oj ? rank : s.rank[j];
            if (std::min(ri, rj) != rank) continue;
            const double d = std::hypot(s.x[j] - s.x[i], s.y[j] - s.y[i]);
            if (d < s.r[i] + s.r[j] + skin)
                out.insert({std::min(s.id[i], s.id[j]), std::max(s.id[i], s.id[j])});
        }
    return out;
}

/// Checks the list: keys consistent with the local indices, strictly sorted, equal to `want`.
void expectPairsAre(const ParticleSystem& sys, const std::set<Key>& want) {
    const ParticleStore& s = sys.store();
    std::set<Key> got;
    for (std::size_t k = 0; k < sys.pairs().size(); ++k) {
        const Pair& q = sys.pairs()[k];
        ASSERT_GE(q.a, 0);
        ASSERT_GE(q.b, 0);
        EXPECT_EQ(s.id[q.a], q.lo);
        EXPECT_EQ(s.id[q.b], q.hi);
        EXPECT_LT(q.lo, q.hi);
        if (k > 0) {
            const Pair& o = sys.pairs()[k - 1];
            EXPECT_TRUE(o.lo < q.lo || (o.lo == q.lo && o.hi < q.hi)) << "pairs not sorted at " << k;
        }
        got.insert({q.lo, q.hi});
    }
    EXPECT_EQ(got.size(), sys.pairs().size()); // no duplicates
    std::vector<Key> missed, extra;
    std::set_difference(want.begin(), want.end(), got.begin(), got.end(), std::back_inserter(missed));
    std::set_difference(got.begin(), got.end(), want.begin(), want.end(), std::back_inserter(extra));
    EXPECT_TRUE(missed.empty()) << missed.size() << " pairs missed, first (" << missed.front().first << ", "
                                << missed.front().second << ")";
    EXPECT_TRUE(extra.empty()) << extra.size() << " extra pairs, first (" << extra.front().first << ", "
                               << extra.front().second << ")";
}
} // namespace

TEST(PiecesNeighbours, LinkedCellsFindEveryPairWithinReachOfBruteForce) {
    std::mt19937_64 rng(2024);
    const double rMax = 1.5e-3, skin = 0.3e-3;
    for (int trial = 0; trial < 4; ++trial) {
        // a loose gas over a wide box, a dense clump, and an elongated strip (one cell tall)
        const double wx = trial == 3 ? 0.2 : 0.04 + 0.03 * trial, wy = trial == 3 ? 2e-3 : 0.03;
        std::uniform_real_distribution<double> ux(-0.5 * wx, 0.5 * wx), uy(0.0, wy), ur(0.4e-3, rMax);
        LawParams p;
        ParticleSystem sys = makeSystem(p, 1e-6);
        sys.setGeometry(rMax, skin);
        const int n = trial == 1 ? 600 : 300;
        std::vector<std::int64_t> ids(static_cast<std::size_t>(n));
        for (int k = 0; k < n; ++k) ids[static_cast<std::size_t>(k)] = 3 * k + 1; // sparse ids
        std::shuffle(ids.begin(), ids.end(), rng); // local order unrelated to id order
        for (int k = 0; k < n; ++k)
            sys.store().addOwned({ids[static_cast<std::size_t>(k)], ux(rng), uy(rng), ur(rng), Motion::Free});
        sys.buildPairs();
        const std::set<Key> want = bruteForcePairs(sys.store(), skin, 0);
        EXPECT_GT(want.size(), static_cast<std::size_t>(n / 4)) << "trial " << trial;
        expectPairsAre(sys, want);
    }
}

TEST(PiecesNeighbours, GhostPairsFollowTheOwnershipRule) {
    // rank 1 with owned particles in [0, 0.03) and ghosts of rank 0 (left) and rank 2 (right):
    // pairs with a rank-0 ghost belong to rank 0, pairs with a rank-2 ghost to us, ghost-ghost never
    std::mt19937_64 rng(99);
    const double rMax = 1.5e-3, skin = 0.3e-3;
    std::uniform_real_distribution<double> uy(0.0, 0.02), ur(0.4e-3, rMax);
    LawParams p;
    ParticleSystem sys = makeSystem(p, 1e-6, noWalls(), {0.0, 0.0}, 1e30, 1);
    sys.setGeometry(rMax, skin);
    std::uniform_real_distribution<double> own(0.0, 0.03);
    std::int64_t id = 0;
    for (int k = 0; k < 200; ++k) sys.store().addOwned({id++, own(rng), uy(rng), ur(rng), Motion::Free});
    std::uniform_real_distribution<double> left(-0.004, 0.0), right(0.03, 0.034);
    for (int k = 0; k < 60; ++k) {
        const bool isLeft = k % 2 == 0;
        const double g[ParticleStore::kGhostDoubles] = {static_cast<double>(1000 + k),
                                                        0.0,
                                                        isLeft ? left(rng) : right(rng),
                                                        uy(rng),
                                                        0.0,
                                                        0.0,
                                                        0.0,
                                                        ur(rng)};
        sys.store().unpackGhost(g, isLeft ? 0 : 2);
    }
    // a ghost-ghost pair of the two sides close together could not be ours anyway; add two ghosts
    // of rank 2 touching each other, which must not pair
    const double g1[ParticleStore::kGhostDoubles] = {2000.0, 0.0, 0.0325, 0.025, 0, 0, 0, 1e-3};
    const double g2[ParticleStore::kGhostDoubles] = {2001.0, 0.0, 0.0335, 0.025, 0, 0, 0, 1e-3};
    sys.store().unpackGhost(g1, 2);
    sys.store().unpackGhost(g2, 2);
    sys.buildPairs();
    const std::set<Key> want = bruteForcePairs(sys.store(), skin, 1);
    EXPECT_EQ(want.count({2000, 2001}), 0u);
    auto rightGhost = [](std::int64_t gid) { return gid >= 2000 || (gid >= 1000 && (gid - 1000) % 2 == 1); };
    int withRight = 0;
    for (const Key& k : want) withRight += rightGhost(k.second);
    EXPECT_GT(withRight, 5);
    expectPairsAre(sys, want);
    // the slots of ghost particles go out to rank 2 only
    ASSERT_EQ(sys.outgoing().size(), 1u);
    EXPECT_EQ(sys.outgoingRank(0), 2);
    EXPECT_EQ(sys.outgoing()[0].size(), static_cast<std::size_t>(withRight));
}

TEST(PiecesNeighbours, RebuildCarriesHistoryOfSurvivingPairsOnly) {
    std::mt19937_64 rng(5);
    const double rMax = 1.5e-3, skin = 0.3e-3;
    std::uniform_real_distribution<double> ux(0.0, 0.05), uy(0.0, 0.03), ur(0.5e-3, rMax);
    std::normal_distribution<double> move(0.0, 0.4e-3);
    LawParams p;
    ParticleSystem sys = makeSystem(p, 1e-6);
    sys.setGeometry(rMax, skin);
    for (int k = 0; k < 300; ++k) sys.store().addOwned({k, ux(rng), uy(rng), ur(rng), Motion::Free});
    sys.buildPairs();
    std::map<Key, double> before;
    for (Pair& q : sys.pairs()) {
        q.h.xi = static_cast<double>(q.lo * 1000 + q.hi);
        q.h.theta = -q.h.xi;
        before[{q.lo, q.hi}] = q.h.xi;
    }
    for (int k = 0; k < 300; ++k) {
        sys.store().x[k] += move(rng);
        sys.store().y[k] += move(rng);
    }
    sys.buildPairs();
    expectPairsAre(sys, bruteForcePairs(sys.store(), skin, 0));
    int kept = 0, fresh = 0;
    for (const Pair& q : sys.pairs()) {
        const auto it = before.find({q.lo, q.hi});
        if (it != before.end()) {
            EXPECT_EQ(q.h.xi, it->second);
            EXPECT_EQ(q.h.theta, -it->second);
            ++kept;
        } else {
            EXPECT_EQ(q.h.xi, 0.0);
            EXPECT_EQ(q.h.theta, 0.0);
            ++fresh;
        }
    }
    EXPECT_GT(kept, 50);
    EXPECT_GT(fresh, 5);
}

// ---------------------------------------------------------------------------------------------
// Bouzidi link fills and the momentum exchange (docs/coupling.md) for one isolated disc

TEST(PiecesCoupling, EveryLinkFillAndTheForceOfOneDiscMatchTheFormulas) {
    namespace q9 = lbdem::d2q9;
    constexpr int NX = 30, NY = 30;
    constexpr double kDx = 1e-3, kDt = 1e-4;
    const lbdem::BlockFrame frame{0, NX, NY, true, true};
    lbdem::PopulationField<lbdem::D2Q9> f(NX, NY);
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> jitter(-0.01, 0.01);
    for (int i = 0; i < q9::Q; ++i)
        for (std::size_t c = 0; c < f.cellsWithGhosts(); ++c) f.dir(i)[c] = q9::w[i] * (1.0 + jitter(rng));
    const lbdem::PopulationField<lbdem::D2Q9> base = [&] {
        lbdem::PopulationField<lbdem::D2Q9> b(NX, NY);
        for (int i = 0; i < q9::Q; ++i) std::copy(f.dir(i), f.dir(i) + f.cellsWithGhosts(), b.dir(i));
        return b;
    }();
    ParticleStore store(kRho);
    // centre (15.3, 14.8) mm: lattice (14.8, 14.3) with cell centres at integers; R = 4.6 cells
    const double vx = 0.2, vy = -0.1, omega = 30.0;
    store.addOwned({7, 15.3e-3, 14.8e-3, 4.6e-3, Motion::Free, vx, vy, omega});
    lbdem::coupling::SolidCoupling c(frame, 1.0, lbdem::UnitConverter(kDx, kDt, 1.0), 0.0);
    c.remap(store, f, 0);
    c.fillColumns(f, 0, frame.nx);

    const double X = 14.8, Y = 14.3, R = 4.6;
    const double ux = vx * kDt / kDx, uy = vy * kDt / kDx, w = omega * kDt; // lattice units
    auto inside = [&](int gx, int gy) { return (gx - X) * (gx - X) + (gy - Y) * (gy - Y) < R * R; };
    long links = 0, solidCells = 0, below = 0, above = 0;
    double fx = 0, fy = 0, tq = 0;
    for (int gx = 0; gx < NX; ++gx)
        for (int gy = 0; gy < NY; ++gy) {
            EXPECT_EQ(c.solid()[static_cast<std::size_t>(f.index(gx, gy))] >= 0, inside(gx, gy))
                << "cell (" << gx << ", " << gy << ")";
            if (inside(gx, gy)) {
                ++solidCells;
                continue;
            }
            for (int i = 1; i < q9::Q; ++i) {
                const int sx = gx + q9::cx[i], sy = gy + q9::cy[i];
                if (!inside(sx, sy)) continue;
                ++links;
                // wall distance by bisection on |x_f + t c_i - X| = R (x_f outside, x_f + c_i inside)
                double a = 0.0, b = 1.0;
                for (int it = 0; it < 200; ++it) {
                    const double m = 0.5 * (a + b);
                    const double px = gx + m * q9::cx[i] - X, py = gy + m * q9::cy[i] - Y;
                    (px * px + py * py < R * R ? b : a) = m;
                }
                const double q = 0.5 * (a + b);
                (q < 0.5 ? below : above) += 1;
                const double rx = gx + q * q9::cx[i] - X, ry = gy + q * q9::cy[i] - Y;
                const double uwx = ux - w * ry, uwy = uy + w * rx; // V + omega x (x_b - X)
                const int o = q9::opp[i];
                const double fi = base.at(i, gx, gy);
                // m = 6 w_i rho0 (c_ibar . u_w), c_ibar = -c_i
                const double mw = 6.0 * q9::w[i] * (-(q9::cx[i] * uwx + q9::cy[i] * uwy));
                const double v =
                    q < 0.5 ? 2.0 * q * fi + (1.0 - 2.0 * q) * base.at(i, gx - q9::cx[i], gy - q9::cy[i]) + mw
                            : (fi + (2.0 * q - 1.0) * base.at(o, gx, gy) + mw) / (2.0 * q);
                EXPECT_NEAR(f.at(o, sx, sy), v, 1e-13)
                    << "link (" << gx << ", " << gy << ") dir " << i << " q " << q;
                // Wen et al.: (c_i - u_w) f*_i - (c_ibar - u_w) f_ibar, less 2 w_i rho0 c_i
                const double lx =
                    (q9::cx[i] - uwx) * fi - (-q9::cx[i] - uwx) * v - 2.0 * q9::w[i] * q9::cx[i];
                const double ly =
                    (q9::cy[i] - uwy) * fi - (-q9::cy[i] - uwy) * v - 2.0 * q9::w[i] * q9::cy[i];
                fx += lx;
                fy += ly;
                tq += rx * ly - ry * lx;
            }
        }
    EXPECT_EQ(c.stats().links, links);
    EXPECT_EQ(c.stats().solidCells, solidCells);
    EXPECT_GT(links, 60);
    EXPECT_GT(below, 10); // both branches of the interpolation are exercised
    EXPECT_GT(above, 10);
    double gfx = 0, gfy = 0, gt = 0;
    int partials = 0;
    for (const auto& p : c.forces()) {
        EXPECT_EQ(p.particle, 7);
        gfx += p.fx;
        gfy += p.fy;
        gt += p.t;
        ++partials;
    }
    EXPECT_GE(partials, 9); // one per column the disc's links start from
    EXPECT_NEAR(gfx, fx, 1e-13);
    EXPECT_NEAR(gfy, fy, 1e-13);
    EXPECT_NEAR(gt, tq, 1e-12);
    // the disc moves right and down through fluid at rest on average: the drag points back
    EXPECT_LT(gfx, 0.0);
    EXPECT_GT(gfy, 0.0);
    EXPECT_LT(gt, 0.0); // and the spin is braked
}
