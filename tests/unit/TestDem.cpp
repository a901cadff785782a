// Serial DEM checks on ParticleSystem (one rank, no ghosts): restitution of a head-on collision
// through the full engine, stick and slip on a slope, bond rupture on the parabolic yield surface in
// tension, shear and a combined path, and energy conservation of an undamped bonded cluster.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "DemTestSupport.hpp"
#include "lbdem/dem/BedGenerator.hpp"
#include "lbdem/dem/ParticleSystem.hpp"

using namespace lbdem::dem;

namespace {
using namespace lbdem::dem::testing;

double criticalDt(double r, double k) {
    return 2.0 * std::sqrt(discMass(r) / k);
}

/// Only the floor, at y = 0, far from any side.
WallSpec floorOnly() {
    WallSpec w = noWalls();
    w.on[2] = true;
    w.xmin = -1;
    w.xmax = 10;
    w.ymin = 0.0;
    w.ymax = 1;
    return w;
}

} // namespace

TEST(Dem, HeadOnCollisionThroughTheEngineRebouncesWithRestitution) {
    for (double en : {0.3, 0.5, 0.9}) {
        LawParams p;
        p.restitution = en;
        const double dt = criticalDt(kR, kKn) / 100.0;
        ParticleSystem s = makeSystem(p, dt, noWalls(), {0.0, 0.0});
        s.store().addOwned({0, 0.0, 0.0, kR, Motion::Free, 0.05, 0.0, 0.0});
        s.store().addOwned({1, 2.0 * kR + 1e-5, 0.0, kR, Motion::Free, -0.05, 0.0, 0.0});
        start(s);
        for (int n = 0; n < 4000; ++n) s.stepSerial(dt, n * dt);
        const auto& st = s.store();
        EXPECT_NEAR((st.vx[1] - st.vx[0]) / 0.1, en, 0.01 * en) << "e_n = " << en;
        EXPECT_NEAR(st.vx[0] + st.vx[1], 0.0, 1e-15); // momentum
    }
}

namespace {
/// A disc resting on the floor under gravity tilted by `angle`; returns (slip distance, rolled
/// distance) after `time`, from rest.
struct SlopeRun {
    double travel, slip, accel;
};
SlopeRun slope(double angleDeg, bool rollingBlocked, double time) {
    LawParams p;
    p.mu = 0.3;
    if (rollingBlocked) {
        p.muRoll = 1e3; // the rolling spring holds any moment: the disc can only slide
        p.kRollRatio = 1.0;
    } else {
        p.muRoll = 0.0;
    }
    const double a = angleDeg * std::numbers::pi / 180.0, g = 9.81;
    const WallSpec w = floorOnly();
    const double dt = criticalDt(kR, kKn) / 50.0;
    ParticleSystem s = makeSystem(p, dt, w, {g * std::sin(a), -g * std::cos(a)});
    const double m = discMass(kR);
    s.store().addOwned({0, 0.0, kR - m * g * std::cos(a) / kKn, kR, Motion::Free, 0, 0, 0});
    start(s);
    const int n = static_cast<int>(time / dt);
    double spin = 0.0, vHalf = 0.0;
    for (int k = 0; k < n; ++k) {
        s.stepSerial(dt, k * dt);
        spin += s.store().w[0] * dt;
        if (k == n / 2) vHalf = s.store().vx[0];
    }
    const double x = s.store().x[0];
    // acceleration from the velocity over the second half (past the start-up of the springs);
    // rolling without slip means x = -spin r
    return {x, x + spin * kR, (s.store().vx[0] - vHalf) / ((n - 1 - n / 2) * dt)};
}
} // namespace

TEST(Dem, DiscOnASlopeSticksBelowAtanMuAndSlidesAbove) {
    const double mu = 0.3, g = 9.81, phi = std::atan(mu) * 180.0 / std::numbers::pi; // 16.7 deg
    // rotation held by the rolling spring: a block-like disc
    const SlopeRun stick = slope(phi - 2.0, true, 0.2);
    EXPECT_LT(std::abs(stick.travel), 1e-5); // elastic creep of the tangential spring only
    const SlopeRun slide = slope(phi + 2.0, true, 0.2);
    const double a = (phi + 2.0) * std::numbers::pi / 180.0;
    EXPECT_NEAR(slide.accel, g * (std::sin(a) - mu * std::cos(a)),
                0.01 * g * (std::sin(a) - mu * std::cos(a)));
    // free to roll: rolls without slip up to atan(3 mu), slips above
    const SlopeRun roll = slope(30.0, false, 0.1); // tan 30 = 0.58 < 3 mu
    EXPECT_NEAR(roll.accel, 2.0 / 3.0 * g * 0.5, 0.01 * g / 3.0);
    EXPECT_LT(std::abs(roll.slip), 1e-3 * std::abs(roll.travel));
    const SlopeRun skid = slope(50.0, false, 0.1); // tan 50 = 1.19 > 3 mu
    EXPECT_GT(std::abs(skid.slip), 0.1 * std::abs(skid.travel));
}

namespace {
/// A bonded pair: particle 0 fixed, particle 1 driven slowly along `dirDeg` (0 = pulling apart
/// along the bond axis, 90 = shearing), from a centre distance 2 r + gap (gap < 0: bonded while
/// pressed together). Returns the bond forces at rupture.
BrokenBond pullBond(double dirDeg, double C, double gap = 1e-5, bool pairYield = false) {
    LawParams p;
    p.bondStrength = C;
    p.yieldOnPairForce = pairYield;
    p.knb = 0.5 * kKn;
    p.ksb = 0.2 * kKn;
    p.bondGap = 0.05 * 2 * kR;
    const double dt = criticalDt(kR, kKn) / 50.0;
    ParticleSystem s = makeSystem(p, dt, noWalls(), {0.0, 0.0});
    const double a = dirDeg * std::numbers::pi / 180.0,
                 v = 2e-4; // m/s: the force grows by < 0.1 % C per step
    s.store().addOwned({0, 0.0, 0.0, kR, Motion::Fixed, 0, 0, 0});
    s.store().addOwned({1, 2.0 * kR + gap, 0.0, kR, Motion::Driven, v * std::cos(a), v * std::sin(a), 0});
    start(s);
    EXPECT_EQ(s.createBonds(s.bondCandidates()), 1);
    for (int n = 0; n < 1000000 && s.brokenBonds().empty(); ++n) s.stepSerial(dt, n * dt);
    EXPECT_EQ(s.brokenBonds().size(), 1u);
    EXPECT_EQ(s.intactBonds(), 0);
    return s.brokenBonds().empty() ? BrokenBond{} : s.brokenBonds().front();
}
} // namespace

TEST(Dem, BondBreaksOnTheParabolicYieldSurface) {
    const double C = 2.0;
    const BrokenBond t = pullBond(0.0, C);
    EXPECT_NEAR(t.tension, C, 0.01 * C);
    EXPECT_NEAR(t.shear, 0.0, 1e-9);
    const BrokenBond s = pullBond(90.0, C);
    EXPECT_NEAR(std::abs(s.shear), 0.5 * C, 0.01 * 0.5 * C);
    EXPECT_LT(std::abs(s.tension), 0.01 * C);
    // combined: displacement u at 45 deg: T = knb u / sqrt2, S = ksb u / sqrt2 on the yield surface
    const BrokenBond c = pullBond(45.0, C);
    const double knb = 0.5 * kKn, ksb = 0.2 * kKn, cs = 0.5 * C;
    // (ksb u / (sqrt2 cs))^2 + knb u / (sqrt2 C) = 1: positive root
    const double qa = ksb * ksb / (2 * cs * cs), qb = knb / (std::sqrt(2.0) * C);
    const double u = (-qb + std::sqrt(qb * qb + 4 * qa)) / (2 * qa);
    EXPECT_NEAR(c.tension, knb * u / std::sqrt(2.0), 0.01 * knb * u / std::sqrt(2.0));
    EXPECT_NEAR(std::abs(c.shear), ksb * u / std::sqrt(2.0), 0.01 * ksb * u / std::sqrt(2.0));
    EXPECT_NEAR(bondYield(c.tension, c.shear, C), 0.0, 0.01);
}

TEST(Dem, PairForceYieldLetsCompressionStrengthenABond) {
    // bonded while pressed together (overlap delta, contact force k_n delta = 0.55 C), then sheared
    const double C = 2.0, delta = 1e-5, press = kKn * delta;
    // bond force only (SPEC): the compression does not enter the yield test
    const BrokenBond b = pullBond(90.0, C, -delta, false);
    EXPECT_NEAR(std::abs(b.shear), 0.5 * C, 0.01 * 0.5 * C);
    // pair force (the seed's wording): T ~ -k_n delta (less the little the shear stroke separates
    // the centres), so the bond holds to S ~ C_s sqrt(1 + k_n delta / C) = 1.24 C_s
    const BrokenBond q = pullBond(90.0, C, -delta, true);
    EXPECT_LT(q.tension, -0.8 * press);
    EXPECT_GT(std::abs(q.shear), 1.2 * 0.5 * C);
    EXPECT_NEAR(bondYield(q.tension, q.shear, C), 0.0, 0.01);
    // pulled apart, the discs separate before the bond yields: both tests agree
    const BrokenBond t = pullBond(0.0, C, -delta, true);
    EXPECT_NEAR(t.tension, C, 0.01 * C);
}

TEST(Dem, UndampedBondedClusterConservesEnergy) {
    LawParams p;
    p.restitution = 1.0;
    p.bondStrength = 1e6; // never breaks
    p.knb = 0.5 * kKn;
    p.ksb = 0.2 * kKn;
    p.bondGap = 0.05 * 2 * kR;
    p.muRoll = 1e12; // the rolling springs never slip (slip is dissipation, not drift)
    // The shear spring makes the system non-holonomic, so velocity Verlet has a secular drift of
    // order dt^2 (measured: 2.4e-5 at dt_crit/20, 3.4e-7 at dt_crit/160 over the same time).
    const double dt = criticalDt(kR, kKn) / 100.0;
    ParticleSystem s = makeSystem(p, dt, noWalls(), {0.0, 0.0});
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double gap = 0.01 * 2 * kR, pitch = 2 * kR + gap;
    int id = 0;
    for (int row = 0; row < 8; ++row)
        for (int col = 0; col < 8; ++col)
            s.store().addOwned({id++, col * pitch + (row % 2) * 0.5 * pitch, row * pitch * std::sqrt(3.0) / 2,
                                kR, Motion::Free, 1e-3 * u(rng), 1e-3 * u(rng), 0.3 * u(rng)});
    start(s);
    ASSERT_GT(s.createBonds(s.bondCandidates()), 150);
    s.computePairForces(0.0);
    s.sumForces();
    const int steps = 10000, window = 1000;
    double first = 0.0, last = 0.0, e0 = s.kineticEnergy() + s.elasticEnergy();
    double dev = 0.0;
    for (int n = 0; n < steps; ++n) {
        s.stepSerial(dt, n * dt);
        const double e = s.kineticEnergy() + s.elasticEnergy();
        if (n < window) first += e / window;
        if (n >= steps - window) last += e / window;
        dev = std::max(dev, std::abs(e - e0) / e0);
    }
    EXPECT_GT(s.intactBonds(), 150);
    RecordProperty("max_relative_deviation", std::to_string(dev));
    std::printf(
        "energy: drift of the 1000-step means over 1e4 steps %.3e, largest instantaneous deviation %.3e\n",
        std::abs(last - first) / first, dev);
    EXPECT_LT(std::abs(last - first) / first, 1e-6);
}

namespace {
/// A disc launched sliding along the floor without spin: friction slows it and spins it up until
/// it rolls, at v0 / (1 + I / (m r^2)) = 2 v0 / 3 for a disc (no rolling resistance).
double rollOutSpeed(std::size_t law, double gammaS) {
    LawParams p;
    p.mu = 0.3;
    p.muRoll = 0.0;
    p.tangential = static_cast<std::uint8_t>(law);
    p.gammaS = gammaS;
    const WallSpec w = floorOnly();
    const double dt = criticalDt(kR, kKn) / 50.0, g = 9.81, m = discMass(kR);
    ParticleSystem s = makeSystem(p, dt, w, {0.0, -g});
    s.store().addOwned({0, 0.0, kR - m * g / kKn, kR, Motion::Free, 0.1, 0, 0});
    start(s);
    for (int k = 0; k < static_cast<int>(0.1 / dt); ++k) {
        s.stepSerial(dt, k * dt);
        if (!std::isfinite(s.store().vx[0])) return std::nan("");
    }
    // rolls at the end; the undamped elastic spring keeps a stick oscillation of ~0.5 % of v0
    EXPECT_NEAR(s.store().w[0] * kR, -s.store().vx[0], 1e-2 * 0.1) << "gamma_s = " << gammaS;
    return s.store().vx[0];
}
} // namespace

TEST(Dem, SlidingDiscRollsOutAtTwoThirdsOfItsSpeedWithEitherTangentialLaw) {
    EXPECT_NEAR(rollOutSpeed(TangentialLaws::indexOf<ElasticTangentialLaw>(), 0.0), 0.1 * 2.0 / 3.0,
                0.01 * 0.1 * 2.0 / 3.0);
    // viscous law, regularisation from soft to far stiffer than m / dt: stable, capped at m_t / (2 dt)
    for (double gamma : {10.0, 1e3, 1e5}) {
        const double v = rollOutSpeed(TangentialLaws::indexOf<ViscousTangentialLaw>(), gamma);
        EXPECT_NEAR(v, 0.1 * 2.0 / 3.0, 0.02 * 0.1 * 2.0 / 3.0) << "gamma_s = " << gamma << " N s/m";
    }
}

TEST(BedGenerator, RefusesACountItCannotPlaceAfterWorkInProportionToWhatItPlaced) {
    // 2000 unit discs in a 40 x 40 box: 98 % cover, which random placement never reaches
    PackingRequest q;
    q.count = 2000;
    q.dmin = q.dmax = 1.0;
    q.box = {0.0, 0.0, 40.0, 40.0};
    q.attemptsBase = 1000;
    q.attemptsPerDisc = 20;
    try {
        randomPacking(q);
        FAIL() << "placed 2000 discs at 98 % cover";
    } catch (const std::runtime_error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("placed only "), std::string::npos) << m;
        EXPECT_NE(m.find(" of 2000 discs"), std::string::npos) << m;
        EXPECT_NE(m.find("% of the box"), std::string::npos) << m;
        EXPECT_NE(m.find("1000 + 20 per disc placed"), std::string::npos) << m;
    }
    // a count the box takes is placed, the same on every call
    q.count = 200;
    const auto a = randomPacking(q), b = randomPacking(q);
    ASSERT_EQ(a.size(), 200u);
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].x, b[k].x);
}
