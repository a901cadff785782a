// The fused pull-stream + collide kernel against the definition f_i(x) <- collide(f_i(x - c_i))
// applied cell by cell (every model and forcing, the ghost layer included in the pulls, column
// ranges that split the lattice), and the refill of cells a disc uncovers against a hand
// computation: the equilibrium at the old wall velocity and the mean density of the neighbours
// that were and stay fluid. Non-temporal stores give the bits of ordinary ones.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "DemTestSupport.hpp"
#include "lbdem/coupling/SolidCoupling.hpp"
#include "lbdem/lbm/Collision.hpp"
#include "lbdem/lbm/PopulationField.hpp"
#include "lbdem/lbm/Stencil.hpp"

namespace q9 = lbdem::d2q9;
using PopulationField = lbdem::PopulationField<lbdem::D2Q9>;

namespace {

void randomField(PopulationField& f, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> jitter(-0.02, 0.02);
    for (int i = 0; i < q9::Q; ++i)
        for (std::size_t c = 0; c < f.cellsWithGhosts(); ++c) f.dir(i)[c] = q9::w[i] * (1.0 + jitter(rng));
}

} // namespace

TEST(PiecesKernel, FusedStreamCollideIsCollideOfThePulledPopulations) {
    constexpr int NX = 11, NY = 7;
    PopulationField src(NX, NY), dst(NX, NY);
    randomField(src, 5);
    for (const lbdem::CollisionModel model : {lbdem::CollisionModel::MRT, lbdem::CollisionModel::BGK})
        for (const double g : {0.0, 1e-5}) {
            lbdem::CollisionParams p;
            p.model = model;
            p.sNu = 1.0 / 0.8;
            p.gx = g;
            p.gy = -0.5 * g;
            const lbdem::StreamCollideFn<lbdem::D2Q9> kernel = lbdem::selectStreamCollide<lbdem::D2Q9>(p);
            // in three column ranges, as the interior and the edges are updated
            kernel(src, dst, 0, 2, p);
            kernel(src, dst, 2, NX - 3, p);
            kernel(src, dst, NX - 3, NX, p);
            double worst = 0.0;
            for (int x = 0; x < NX; ++x)
                for (int y = 0; y < NY; ++y) {
                    double f[9];
                    for (int i = 0; i < q9::Q; ++i) f[i] = src.at(i, x - q9::cx[i], y - q9::cy[i]);
                    double mass = 0.0, jx = 0.0, jy = 0.0;
                    for (int i = 0; i < q9::Q; ++i) {
                        mass += f[i];
                        jx += q9::cx[i] * f[i];
                        jy += q9::cy[i] * f[i];
                    }
                    lbdem::collideCell<lbdem::D2Q9>(f, p);
                    double m2 = 0.0, jx2 = 0.0, jy2 = 0.0;
                    for (int i = 0; i < q9::Q; ++i) {
                        worst = std::max(worst, std::abs(dst.at(i, x, y) - f[i]));
                        m2 += dst.at(i, x, y);
                        jx2 += q9::cx[i] * dst.at(i, x, y);
                        jy2 += q9::cy[i] * dst.at(i, x, y);
                    }
                    // the collision keeps the mass and adds the Guo force density rho g to the momentum
                    EXPECT_NEAR(m2, mass, 1e-14);
                    EXPECT_NEAR(jx2, jx + mass * p.gx, 1e-14);
                    EXPECT_NEAR(jy2, jy + mass * p.gy, 1e-14);
                }
            EXPECT_LT(worst, 1e-15) << lbdem::describe(p);
        }
}

// Non-temporal stores write the same bits as ordinary ones: columns longer than the kernel's
// buffer (several blocks of it), with an unaligned head and a tail (the rows are not a multiple of
// a cache line), and columns shorter than one line (head only).
TEST(PiecesKernel, StreamingStoresWriteTheBitsOfOrdinaryStores) {
    for (const int ny : {613, 5}) {
        const int nx = 6;
        PopulationField src(nx, ny), cached(nx, ny), streamed(nx, ny);
        randomField(src, 11);
        for (const lbdem::CollisionModel model : {lbdem::CollisionModel::MRT, lbdem::CollisionModel::BGK})
            for (const double g : {0.0, 1e-5}) {
                lbdem::CollisionParams p;
                p.model = model;
                p.sNu = 1.0 / 0.53;
                p.gx = g;
                p.gy = 0.3 * g;
                lbdem::selectStreamCollide<lbdem::D2Q9>(p, lbdem::StoreMode::Cached)(src, cached, 0, nx, p);
                // every cell poisoned first: the streaming kernel must write each one
                for (int i = 0; i < q9::Q; ++i)
                    for (std::size_t c = 0; c < streamed.cellsWithGhosts(); ++c) streamed.dir(i)[c] = NAN;
                const lbdem::StreamCollideFn<lbdem::D2Q9> stream =
                    lbdem::selectStreamCollide<lbdem::D2Q9>(p, lbdem::StoreMode::Streaming);
                stream(src, streamed, 0, 2, p);
                stream(src, streamed, 2, nx, p);
                long differ = 0;
                for (int i = 0; i < q9::Q; ++i)
                    for (int x = 0; x < nx; ++x)
                        for (int y = 0; y < ny; ++y) {
                            const double a = cached.at(i, x, y), b = streamed.at(i, x, y);
                            differ += std::memcmp(&a, &b, sizeof a) != 0;
                        }
                EXPECT_EQ(differ, 0) << lbdem::describe(p) << ", ny = " << ny;
            }
    }
}

TEST(PiecesRefill, UncoveredCellsGetTheWallVelocityEquilibriumAtTheMeanFluidDensity) {
    using namespace lbdem::dem;
    constexpr int NX = 30, NY = 30;
    constexpr double kDx = 1e-3, kDt = 1e-4;
    const lbdem::BlockFrame frame{0, NX, NY, true, true};
    PopulationField f(NX, NY);
    // a density that varies from cell to cell, so the neighbours' mean is not any one of them
    for (int x = -1; x <= NX; ++x)
        for (int y = -1; y <= NY; ++y)
            for (int i = 0; i < q9::Q; ++i)
                f.at(i, x, y) =
                    q9::equilibrium(i, 1.0 + 0.01 * x + 0.003 * y + 0.002 * ((x * 7 + y * 3) % 5), 0.0, 0.0);
    ParticleStore store(lbdem::dem::testing::kRho);
    const double vx = 0.3, vy = -0.2, omega = 20.0;
    store.addOwned({3, 14.6e-3, 15.2e-3, 4.3e-3, Motion::Free, vx, vy, omega});
    lbdem::coupling::SolidCoupling c(frame, 1.0, lbdem::UnitConverter(kDx, kDt, 1.0), 0.0);
    c.setRefill(lbdem::coupling::SolidCoupling::Refill::Equilibrium); // the extrapolated one: below
    c.remap(store, f, 0);
    const std::vector<int> before = c.solid();
    // the wall as the first map placed it (lattice units, cell centres at integers)
    const double X = 14.6 - 0.5, Y = 15.2 - 0.5, ux = vx * kDt / kDx, uy = vy * kDt / kDx, w = omega * kDt;
    store.x[0] += 1.7e-3; // moves 1.7 cells right: cells on its left are uncovered
    store.y[0] -= 0.4e-3;
    c.remap(store, f, 0);
    const std::vector<int> after = c.solid();
    const PopulationField old = [&] {
        PopulationField o(NX, NY);
        for (int i = 0; i < q9::Q; ++i) std::copy(f.dir(i), f.dir(i) + f.cellsWithGhosts(), o.dir(i));
        return o;
    }();
    c.applyEarlyRefills(f);
    c.applyLateRefills(f);
    int refilled = 0;
    for (int x = 0; x < NX; ++x)
        for (int y = 0; y < NY; ++y) {
            const int k = f.index(x, y);
            if (!(before[static_cast<std::size_t>(k)] >= 0 && after[static_cast<std::size_t>(k)] < 0)) {
                for (int i = 0; i < q9::Q; ++i) ASSERT_EQ(f.at(i, x, y), old.at(i, x, y)) << x << " " << y;
                continue;
            }
            ++refilled;
            double rho = 0.0;
            int n = 0;
            for (int i = 1; i < q9::Q; ++i) {
                const int nx = x + q9::cx[i], ny = y + q9::cy[i];
                if (nx < 0 || nx >= NX || ny < 0 || ny >= NY) continue; // domain edges: walls here
                const int nb = f.index(nx, ny);
                if (before[static_cast<std::size_t>(nb)] >= 0 || after[static_cast<std::size_t>(nb)] >= 0)
                    continue;
                double r = 0.0;
                for (int j = 0; j < q9::Q; ++j) r += old.at(j, nx, ny);
                rho += r;
                ++n;
            }
            ASSERT_GT(n, 0);
            rho /= n;
            const double wx = ux - w * (y - Y), wy = uy + w * (x - X);
            for (int i = 0; i < q9::Q; ++i)
                EXPECT_NEAR(f.at(i, x, y), q9::equilibrium(i, rho, wx, wy), 1e-15)
                    << x << " " << y << " " << i;
        }
    EXPECT_GE(refilled, 8); // a 1.7-cell move of a disc of radius 4.3 uncovers about 2 R x 1.7 cells
}

// The extrapolated refill (the default): that equilibrium plus the non-equilibrium part of the old
// fluid neighbour whose direction is nearest the outward normal of the circle that left the cell;
// with Refill::Equilibrium the bare equilibrium. The fluid carries a shear (its populations are not
// at equilibrium), so the two differ.
TEST(PiecesRefill, ExtrapolatedRefillAddsTheNormalNeighboursNonEquilibrium) {
    using namespace lbdem::dem;
    constexpr int NX = 30, NY = 30;
    constexpr double kDx = 1e-3, kDt = 1e-4;
    const lbdem::BlockFrame frame{0, NX, NY, true, true};
    auto field = [&] {
        PopulationField f(NX, NY);
        for (int x = -1; x <= NX; ++x)
            for (int y = -1; y <= NY; ++y)
                for (int i = 0; i < q9::Q; ++i)
                    f.at(i, x, y) = q9::equilibrium(i, 1.0 + 0.01 * x + 0.003 * y, 0.02 * y / NY, 0.0) +
                                    1e-3 * q9::w[i] * q9::cx[i] * q9::cy[i] * (1.0 + 0.1 * x);
        return f;
    };
    for (const auto mode : {lbdem::coupling::SolidCoupling::Refill::Extrapolated,
                            lbdem::coupling::SolidCoupling::Refill::Equilibrium}) {
        PopulationField f = field();
        ParticleStore store(lbdem::dem::testing::kRho);
        store.addOwned({3, 14.6e-3, 15.2e-3, 4.3e-3, Motion::Free, 0.3, -0.2, 20.0});
        lbdem::coupling::SolidCoupling c(frame, 1.0, lbdem::UnitConverter(kDx, kDt, 1.0), 0.0);
        c.setRefill(mode);
        c.remap(store, f, 0);
        const std::vector<int> before = c.solid();
        const double X = 14.6 - 0.5, Y = 15.2 - 0.5, ux = 0.3 * kDt / kDx, uy = -0.2 * kDt / kDx,
                     w = 20.0 * kDt;
        store.x[0] += 1.7e-3;
        store.y[0] -= 0.4e-3;
        c.remap(store, f, 0);
        const std::vector<int> after = c.solid();
        const PopulationField old = field();
        c.applyEarlyRefills(f);
        c.applyLateRefills(f);
        int refilled = 0, differ = 0;
        for (int x = 0; x < NX; ++x)
            for (int y = 0; y < NY; ++y) {
                const int k = f.index(x, y);
                if (!(before[static_cast<std::size_t>(k)] >= 0 && after[static_cast<std::size_t>(k)] < 0))
                    continue;
                ++refilled;
                double rho = 0.0, best = -2.0;
                int n = 0, along = -1;
                for (int i = 1; i < q9::Q; ++i) {
                    const int nx = x + q9::cx[i], ny = y + q9::cy[i];
                    if (nx < 0 || nx >= NX || ny < 0 || ny >= NY) continue;
                    const int nb = f.index(nx, ny);
                    if (before[static_cast<std::size_t>(nb)] >= 0 || after[static_cast<std::size_t>(nb)] >= 0)
                        continue;
                    for (int j = 0; j < q9::Q; ++j) rho += old.at(j, nx, ny);
                    ++n;
                    const double cosine = (q9::cx[i] * (x - X) + q9::cy[i] * (y - Y)) /
                                          std::hypot(double(q9::cx[i]), double(q9::cy[i]));
                    if (cosine > best) {
                        best = cosine;
                        along = nb;
                    }
                }
                ASSERT_GT(n, 0);
                rho /= n;
                double rn, jx, jy;
                old.moments(along, rn, jx, jy);
                const double wx = ux - w * (y - Y), wy = uy + w * (x - X);
                for (int i = 0; i < q9::Q; ++i) {
                    const double neq = old.dir(i)[along] - q9::equilibrium(i, rn, jx / rn, jy / rn);
                    const double want =
                        q9::equilibrium(i, rho, wx, wy) +
                        (mode == lbdem::coupling::SolidCoupling::Refill::Extrapolated ? neq : 0.0);
                    EXPECT_NEAR(f.at(i, x, y), want, 1e-15) << x << " " << y << " " << i;
                    differ += std::abs(neq) > 1e-6;
                }
            }
        EXPECT_GE(refilled, 8);
        EXPECT_GT(differ, refilled); // the shear's non-equilibrium part is there to add
    }
}
