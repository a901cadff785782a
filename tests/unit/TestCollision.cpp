// Collision invariants: conservation, equilibrium as fixed point, MRT with equal rates == BGK,
// Guo forcing adds exactly F to the momentum.
#include <gtest/gtest.h>

#include <random>

#include "lbdem/lbm/Collision.hpp"
#include "lbdem/lbm/Stencil.hpp"

using namespace lbdem;
using namespace lbdem::d2q9;

namespace {
void randomState(double f[9], std::mt19937& rng) {
    std::uniform_real_distribution<double> d(-0.02, 0.02);
    const double rho = 1.0 + d(rng), ux = d(rng) * 3, uy = d(rng) * 3;
    for (int i = 0; i < Q; ++i) f[i] = equilibrium(i, rho, ux, uy) * (1.0 + d(rng));
}
void moments(const double f[9], double& rho, double& jx, double& jy) {
    rho = jx = jy = 0;
    for (int i = 0; i < Q; ++i) {
        rho += f[i];
        jx += cx[i] * f[i];
        jy += cy[i] * f[i];
    }
}
} // namespace

TEST(Collision, ConservesMassAndMomentum) {
    std::mt19937 rng(1);
    for (CollisionModel m : {CollisionModel::MRT, CollisionModel::BGK}) {
        CollisionParams p;
        p.model = m;
        p.sNu = 1.0 / 0.56;
        for (int k = 0; k < 100; ++k) {
            double f[9];
            randomState(f, rng);
            double r0, x0, y0, r1, x1, y1;
            moments(f, r0, x0, y0);
            collideCell<D2Q9>(f, p);
            moments(f, r1, x1, y1);
            EXPECT_NEAR(r1, r0, 1e-15);
            EXPECT_NEAR(x1, x0, 1e-16);
            EXPECT_NEAR(y1, y0, 1e-16);
        }
    }
}

TEST(Collision, EquilibriumIsFixedPoint) {
    for (CollisionModel m : {CollisionModel::MRT, CollisionModel::BGK}) {
        CollisionParams p;
        p.model = m;
        p.sNu = 1.3;
        double f[9], g[9];
        for (int i = 0; i < Q; ++i) f[i] = g[i] = equilibrium(i, 1.01, 0.05, -0.03);
        collideCell<D2Q9>(f, p);
        for (int i = 0; i < Q; ++i) EXPECT_NEAR(f[i], g[i], 1e-15);
    }
}

TEST(Collision, MrtWithEqualRatesIsBgk) {
    std::mt19937 rng(2);
    CollisionParams mrt, bgk;
    mrt.model = CollisionModel::MRT;
    bgk.model = CollisionModel::BGK;
    mrt.sNu = mrt.sE = mrt.sEps = mrt.sQ = bgk.sNu = 1.0 / 0.7;
    mrt.gx = bgk.gx = 1e-5;
    mrt.gy = bgk.gy = -2e-5;
    for (int k = 0; k < 50; ++k) {
        double f[9], g[9];
        randomState(f, rng);
        for (int i = 0; i < Q; ++i) g[i] = f[i];
        collideCell<D2Q9>(f, mrt);
        collideCell<D2Q9>(g, bgk);
        for (int i = 0; i < Q; ++i) EXPECT_NEAR(f[i], g[i], 2e-16);
    }
}

TEST(Collision, GuoForcingAddsTheForce) {
    std::mt19937 rng(3);
    for (CollisionModel m : {CollisionModel::MRT, CollisionModel::BGK}) {
        CollisionParams p;
        p.model = m;
        p.sNu = 1.0 / 0.9;
        p.gx = 3e-5;
        p.gy = -1e-5;
        double f[9];
        randomState(f, rng);
        double r0, x0, y0, r1, x1, y1;
        moments(f, r0, x0, y0);
        collideCell<D2Q9>(f, p);
        moments(f, r1, x1, y1);
        EXPECT_NEAR(r1, r0, 1e-15);
        EXPECT_NEAR(x1 - x0, r0 * p.gx, 1e-16);
        EXPECT_NEAR(y1 - y0, r0 * p.gy, 1e-16);
    }
}
