// The stencils and their collision, for every descriptor the fluid is built for (D2Q9, D3Q19):
// isotropy of the velocity sets to fourth order; the D3Q19 moment basis (orthogonal rows, the
// equilibrium and forcing moments equal to M applied to the second-order equilibrium and to Guo's
// forcing term); the collision's invariants (mass, momentum plus the force, equilibrium as a fixed
// point, MRT with equal rates is BGK) and the generic MRT against a dense M^-1 S M written with
// Eigen; the fused kernel against the definition f_i(x) <- collide(f_i(x - c_i)) on a field with
// ghosts, streaming stores bit for bit ordinary ones; and a 3D decaying Beltrami (ABC) flow, an
// exact Navier-Stokes solution varying along all three axes, converging at second order.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include "lbdem/lbm/Collision.hpp"
#include "lbdem/lbm/Moments.hpp"
#include "lbdem/lbm/PopulationField.hpp"
#include "lbdem/lbm/Stencil.hpp"

using namespace lbdem;

namespace {

template <class L> using Vec = std::array<double, L::D>;

template <class L> std::array<double, L::Q> randomState(std::mt19937& rng, Vec<L>* uOut = nullptr) {
    std::uniform_real_distribution<double> d(-0.02, 0.02);
    const double rho = 1.0 + d(rng);
    Vec<L> u;
    for (auto& v : u) v = 3.0 * d(rng);
    std::array<double, L::Q> f;
    for (int i = 0; i < L::Q; ++i) f[i] = equilibrium<L>(i, rho, u) * (1.0 + d(rng));
    if (uOut) *uOut = u;
    return f;
}

template <class L> void moments(const std::array<double, L::Q>& f, double& rho, Vec<L>& j) {
    rho = 0.0;
    j.fill(0.0);
    for (int i = 0; i < L::Q; ++i) {
        rho += f[i];
        for (int d = 0; d < L::D; ++d) j[d] += L::c[i][d] * f[i];
    }
}

template <class L> CollisionParams params(CollisionModel m, double sNu, double g) {
    CollisionParams p = defaultCollision<L>(sNu);
    p.model = m;
    p.gx = g;
    p.gy = -0.5 * g;
    if constexpr (L::D == 3) p.gz = 0.25 * g;
    return p;
}

} // namespace

template <class L> class Stencils : public ::testing::Test {};
using AllStencils = ::testing::Types<D2Q9, D3Q19>;
TYPED_TEST_SUITE(Stencils, AllStencils);

TYPED_TEST(Stencils, AreIsotropicToFourthOrderWithOppositesThatReverse) {
    using L = TypeParam;
    double w = 0.0;
    for (int i = 0; i < L::Q; ++i) {
        w += L::w[i];
        for (int d = 0; d < L::D; ++d) EXPECT_EQ(L::c[L::opp[i]][d], -L::c[i][d]) << "direction " << i;
    }
    EXPECT_NEAR(w, 1.0, 1e-15);
    for (int a = 0; a < L::D; ++a)
        for (int b = 0; b < L::D; ++b) {
            double s1 = 0.0, s2 = 0.0;
            for (int i = 0; i < L::Q; ++i) {
                s1 += L::w[i] * L::c[i][a];
                s2 += L::w[i] * L::c[i][a] * L::c[i][b];
            }
            EXPECT_NEAR(s1, 0.0, 1e-15);
            EXPECT_NEAR(s2, a == b ? cs2 : 0.0, 1e-15);
            for (int c = 0; c < L::D; ++c)
                for (int e = 0; e < L::D; ++e) {
                    double s4 = 0.0;
                    for (int i = 0; i < L::Q; ++i)
                        s4 += L::w[i] * L::c[i][a] * L::c[i][b] * L::c[i][c] * L::c[i][e];
                    const double iso =
                        cs2 * cs2 * ((a == b && c == e) + (a == c && b == e) + (a == e && b == c));
                    EXPECT_NEAR(s4, iso, 1e-15) << a << b << c << e;
                }
        }
    // the directions that cross a face normal to x, each way
    for (int i : eastwardOf<L>) EXPECT_EQ(L::c[i][0], 1);
    for (int i : westwardOf<L>) EXPECT_EQ(L::c[i][0], -1);
}

TYPED_TEST(Stencils, CollisionConservesMassAddsTheForceAndKeepsEquilibrium) {
    using L = TypeParam;
    std::mt19937 rng(1);
    for (const CollisionModel m : {CollisionModel::MRT, CollisionModel::BGK})
        for (const double g : {0.0, 3e-5}) {
            const CollisionParams p = params<L>(m, 1.0 / 0.56, g);
            const std::array<double, 3> gv = {p.gx, p.gy, p.gz};
            for (int k = 0; k < 100; ++k) {
                std::array<double, L::Q> f = randomState<L>(rng);
                double r0, r1;
                Vec<L> j0, j1;
                moments<L>(f, r0, j0);
                collideCell<L>(f.data(), p);
                moments<L>(f, r1, j1);
                EXPECT_NEAR(r1, r0, 1e-15);
                for (int d = 0; d < L::D; ++d)
                    EXPECT_NEAR(j1[d] - j0[d], r0 * gv[d], 1e-16) << describe(p, L::D);
            }
            if (g != 0.0) continue;
            std::array<double, L::Q> f, e;
            Vec<L> u;
            for (int d = 0; d < L::D; ++d) u[d] = 0.05 - 0.03 * d;
            for (int i = 0; i < L::Q; ++i) f[i] = e[i] = equilibrium<L>(i, 1.01, u);
            collideCell<L>(f.data(), p);
            for (int i = 0; i < L::Q; ++i) EXPECT_NEAR(f[i], e[i], 1e-15) << describe(p, L::D);
        }
}

TYPED_TEST(Stencils, MrtWithEqualRatesIsBgk) {
    using L = TypeParam;
    std::mt19937 rng(2);
    for (const double g : {0.0, 1e-5}) {
        CollisionParams mrt = params<L>(CollisionModel::MRT, 1.0 / 0.7, g);
        CollisionParams bgk = params<L>(CollisionModel::BGK, 1.0 / 0.7, g);
        mrt.sE = mrt.sEps = mrt.sQ = mrt.sPi = mrt.sM = mrt.sNu;
        for (int k = 0; k < 50; ++k) {
            std::array<double, L::Q> f = randomState<L>(rng), h = f;
            collideCell<L>(f.data(), mrt);
            collideCell<L>(h.data(), bgk);
            for (int i = 0; i < L::Q; ++i) EXPECT_NEAR(f[i], h[i], 4e-16);
        }
    }
}

/// The moment basis of L as a dense matrix.
template <class L> Eigen::Matrix<double, L::Q, L::Q> basisMatrix() {
    Eigen::Matrix<double, L::Q, L::Q> M;
    for (int k = 0; k < L::Q; ++k)
        for (int i = 0; i < L::Q; ++i) M(k, i) = MomentBasis<L>::M[k][i];
    return M;
}

// D3Q19's basis: orthogonal rows, and the equilibrium and forcing moments the generic MRT uses are
// M applied to the populations they stand for.
TEST(Stencils3D, D3Q19BasisIsOrthogonalWithTheMomentsOfTheEquilibriumAndOfGuoForcing) {
    using L = D3Q19;
    using B = MomentBasis<L>;
    constexpr int Q = L::Q;
    const Eigen::Matrix<double, Q, Q> M = basisMatrix<L>();
    const Eigen::Matrix<double, Q, Q> G = M * M.transpose();
    const auto norms = rowNorms<B>();
    for (int k = 0; k < Q; ++k)
        for (int l = 0; l < Q; ++l) EXPECT_EQ(G(k, l), k == l ? norms[k] : 0.0) << k << ", " << l;
    // the published norms (d'Humieres et al. 2002): 19, 2394, 252, 10, 40, 10, 40, 10, 40, 36, 72,
    // 12, 24, 4, 4, 4, 8, 8, 8
    const std::array<int, Q> published = {19, 2394, 252, 10, 40, 10, 40, 10, 40, 36,
                                          72, 12,   24,  4,  4,  4,  8,  8,  8};
    EXPECT_EQ(norms, published);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> d(-0.1, 0.1);
    for (int k = 0; k < 20; ++k) {
        const double rho = 1.0 + d(rng);
        const std::array<double, 3> u = {d(rng), d(rng), d(rng)}, F = {d(rng), d(rng), d(rng)};
        Eigen::Matrix<double, Q, 1> feq, guo;
        for (int i = 0; i < Q; ++i) {
            feq(i) = equilibrium<L>(i, rho, u);
            double cu = 0.0, cF = 0.0, uF = 0.0;
            for (int a = 0; a < 3; ++a) {
                cu += L::c[i][a] * u[a];
                cF += L::c[i][a] * F[a];
                uF += u[a] * F[a];
            }
            guo(i) = L::w[i] * (3.0 * (cF - uF) + 9.0 * cu * cF);
        }
        const Eigen::Matrix<double, Q, 1> mf = M * feq, mg = M * guo;
        std::array<double, Q> meq, fm;
        B::equilibrium(rho, u, meq);
        B::forcing(u, F, fm);
        for (int r = 0; r < Q; ++r) {
            EXPECT_NEAR(meq[r], mf(r), 1e-13) << "equilibrium moment " << r;
            EXPECT_NEAR(fm[r], mg(r), 1e-13) << "forcing moment " << r;
        }
    }
}

// The generic MRT of D3Q19's kernel (sums and differences of opposite pairs, zero terms dropped at
// compile time) against the dense definition
// f* = f - M^-1 [S (M f - m_eq) - (I - S/2) M F_i].
TEST(Stencils3D, D3Q19MrtIsTheDenseMomentSpaceCollision) {
    using L = D3Q19;
    using B = MomentBasis<L>;
    constexpr int Q = L::Q;
    const Eigen::Matrix<double, Q, Q> M = basisMatrix<L>();
    const Eigen::Matrix<double, Q, Q> Minv = M.inverse();
    std::mt19937 rng(4);
    for (const double g : {0.0, 2e-5}) {
        CollisionParams p = params<L>(CollisionModel::MRT, 1.0 / 0.6, g);
        Eigen::Matrix<double, Q, 1> s;
        for (int k = 0; k < Q; ++k) // a conserved row's rate is any: m - m_eq is -F/2 or 0 there
            s(k) = B::rate[k] == MomentRate::Conserved ? 1.0 : rateOf(B::rate[k], p);
        for (int t = 0; t < 30; ++t) {
            std::array<double, Q> f = randomState<L>(rng);
            Eigen::Matrix<double, Q, 1> fv;
            for (int i = 0; i < Q; ++i) fv(i) = f[i];
            const Eigen::Matrix<double, Q, 1> m = M * fv;
            const double rho = m(0);
            const std::array<double, 3> F = {rho * p.gx, rho * p.gy, rho * p.gz};
            const std::array<double, 3> u = {(m(3) + 0.5 * F[0]) / rho, (m(5) + 0.5 * F[1]) / rho,
                                             (m(7) + 0.5 * F[2]) / rho};
            std::array<double, Q> meq, fm;
            B::equilibrium(rho, u, meq);
            B::forcing(u, F, fm);
            Eigen::Matrix<double, Q, 1> delta;
            for (int k = 0; k < Q; ++k) delta(k) = s(k) * (m(k) - meq[k]) - (1.0 - 0.5 * s(k)) * fm[k];
            const Eigen::Matrix<double, Q, 1> expected = fv - Minv * delta;
            collideCell<L>(f.data(), p);
            for (int i = 0; i < Q; ++i)
                EXPECT_NEAR(f[i], expected(i), 2e-15) << "g " << g << " direction " << i;
        }
    }
}

namespace {

template <class L> void randomField(PopulationField<L>& f, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> jitter(-0.02, 0.02);
    for (int i = 0; i < L::Q; ++i)
        for (std::size_t c = 0; c < f.cellsWithGhosts(); ++c) f.dir(i)[c] = L::w[i] * (1.0 + jitter(rng));
}

/// Calls fn(cell) for every interior cell of the field, x slowest.
template <class L, class Fn> void forInterior(const PopulationField<L>& f, Fn&& fn) {
    typename PopulationField<L>::Extent x{};
    const auto& n = f.extent();
    std::size_t total = 1;
    for (int d = 0; d < L::D; ++d) total *= static_cast<std::size_t>(n[d]);
    for (std::size_t k = 0; k < total; ++k) {
        std::size_t r = k;
        for (int d = L::D - 1; d >= 0; --d) {
            x[d] = static_cast<int>(r % static_cast<std::size_t>(n[d]));
            r /= static_cast<std::size_t>(n[d]);
        }
        fn(x);
    }
}

/// Every ghost of a fully periodic field from the interior cell it images (faces, edges, corners).
template <class L> void fillPeriodicGhosts(PopulationField<L>& f) {
    typename PopulationField<L>::Extent e = f.extent(), x{}, w{};
    for (auto& v : e) v += 2;
    std::size_t total = 1;
    for (int d = 0; d < L::D; ++d) total *= static_cast<std::size_t>(e[d]);
    for (std::size_t k = 0; k < total; ++k) {
        std::size_t r = k;
        bool ghost = false;
        for (int d = L::D - 1; d >= 0; --d) {
            x[d] = static_cast<int>(r % static_cast<std::size_t>(e[d])) - 1;
            r /= static_cast<std::size_t>(e[d]);
            w[d] = (x[d] + f.n(d)) % f.n(d);
            ghost = ghost || x[d] != w[d];
        }
        if (!ghost) continue;
        const int to = f.index(x), from = f.index(w);
        for (int i = 0; i < L::Q; ++i) f.dir(i)[to] = f.dir(i)[from];
    }
}

template <class L> typename PopulationField<L>::Extent extentFor(int a, int b, int c) {
    if constexpr (L::D == 2)
        return {a, b};
    else
        return {a, b, c};
}

} // namespace

TYPED_TEST(Stencils, FusedKernelIsCollideOfThePulledPopulations) {
    using L = TypeParam;
    const auto n = extentFor<L>(7, 5, 6);
    PopulationField<L> src(n), dst(n);
    randomField(src, 5);
    for (const CollisionModel model : {CollisionModel::MRT, CollisionModel::BGK})
        for (const double g : {0.0, 1e-5}) {
            const CollisionParams p = params<L>(model, 1.0 / 0.8, g);
            const StreamCollideFn<L> kernel = selectStreamCollide<L>(p);
            kernel(src, dst, 0, 2, p); // in three ranges of x, as the interior and the edges are updated
            kernel(src, dst, 2, n[0] - 3, p);
            kernel(src, dst, n[0] - 3, n[0], p);
            double worst = 0.0;
            forInterior(src, [&](const auto& x) {
                std::array<double, L::Q> f;
                for (int i = 0; i < L::Q; ++i) {
                    auto from = x;
                    for (int d = 0; d < L::D; ++d) from[d] -= L::c[i][d];
                    f[i] = src.dir(i)[src.index(from)];
                }
                collideCell<L>(f.data(), p);
                for (int i = 0; i < L::Q; ++i)
                    worst = std::max(worst, std::abs(dst.dir(i)[dst.index(x)] - f[i]));
            });
            EXPECT_LT(worst, 1e-15) << describe(p, L::D);
        }
}

TYPED_TEST(Stencils, StreamingStoresWriteTheBitsOfOrdinaryStores) {
    using L = TypeParam;
    for (const int line : {613, 5}) { // longer than the kernel's buffer with a tail; shorter than a line
        const auto n = L::D == 2 ? extentFor<L>(6, line, 0) : extentFor<L>(3, 4, line);
        PopulationField<L> src(n), cached(n), streamed(n);
        randomField(src, 11);
        for (const CollisionModel model : {CollisionModel::MRT, CollisionModel::BGK})
            for (const double g : {0.0, 1e-5}) {
                const CollisionParams p = params<L>(model, 1.0 / 0.53, g);
                selectStreamCollide<L>(p, StoreMode::Cached)(src, cached, 0, n[0], p);
                for (int i = 0; i < L::Q; ++i) // every cell poisoned first: the streaming kernel writes each
                    for (std::size_t c = 0; c < streamed.cellsWithGhosts(); ++c) streamed.dir(i)[c] = NAN;
                const StreamCollideFn<L> stream = selectStreamCollide<L>(p, StoreMode::Streaming);
                stream(src, streamed, 0, 1, p);
                stream(src, streamed, 1, n[0], p);
                long differ = 0;
                forInterior(src, [&](const auto& x) {
                    for (int i = 0; i < L::Q; ++i) {
                        const double a = cached.dir(i)[cached.index(x)],
                                     b = streamed.dir(i)[streamed.index(x)];
                        differ += std::memcmp(&a, &b, sizeof a) != 0;
                    }
                });
                EXPECT_EQ(differ, 0) << describe(p, L::D) << ", line " << line;
            }
    }
}

namespace {

/// A decaying ABC (Beltrami) flow in a periodic cube of side N cells: u = (sin kz + cos ky,
/// sin kx + cos kz, sin ky + cos kx) U exp(-nu k^2 t), an exact Navier-Stokes solution (its
/// nonlinear term is the gradient of |u|^2 / 2). Diffusive scaling: U = U0 (16 / N), nu fixed, the
/// run ends at the same physical time. Returns the relative L2 error of the velocity.
double beltramiError(int N, CollisionModel model) {
    using L = D3Q19;
    const double nu = 0.05, U = 0.02 * 16.0 / N;
    const double k = 2.0 * std::numbers::pi / N;
    const long steps = std::lround(0.25 / (nu * k * k)); // a quarter of an e-fold of the velocity
    CollisionParams p = defaultCollision<L>(1.0 / (3.0 * nu + 0.5));
    p.model = model;
    PopulationField<L> a(N, N, N), b(N, N, N);
    auto velocity = [&](double x, double y, double z, double decay) {
        return std::array<double, 3>{U * decay * (std::sin(k * z) + std::cos(k * y)),
                                     U * decay * (std::sin(k * x) + std::cos(k * z)),
                                     U * decay * (std::sin(k * y) + std::cos(k * x))};
    };
    forInterior(a, [&](const auto& x) {
        const auto u = velocity(x[0], x[1], x[2], 1.0);
        const double rho = 1.0 - 1.5 * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]); // p = -|u|^2 / 2
        for (int i = 0; i < L::Q; ++i) a.dir(i)[a.index(x)] = equilibrium<L>(i, rho, u);
    });
    const StreamCollideFn<L> kernel = selectStreamCollide<L>(p);
    PopulationField<L>*src = &a, *dst = &b;
    for (long s = 0; s < steps; ++s) {
        fillPeriodicGhosts(*src);
        kernel(*src, *dst, 0, N, p);
        std::swap(src, dst);
    }
    const double decay = std::exp(-nu * k * k * static_cast<double>(steps));
    double err = 0.0, ref = 0.0;
    forInterior(*src, [&](const auto& x) {
        double rho;
        std::array<double, 3> j;
        src->moments(src->index(x), rho, j);
        const auto u = velocity(x[0], x[1], x[2], decay);
        for (int d = 0; d < 3; ++d) {
            err += (j[d] / rho - u[d]) * (j[d] / rho - u[d]);
            ref += u[d] * u[d];
        }
    });
    return std::sqrt(err / ref);
}

} // namespace

TEST(Stencils3D, BeltramiFlowDecaysAtSecondOrder) {
    for (const CollisionModel model : {CollisionModel::MRT, CollisionModel::BGK}) {
        const double e16 = beltramiError(16, model), e32 = beltramiError(32, model);
        const double order = std::log2(e16 / e32);
        std::printf("[ Beltrami ] %s: relative L2 error %.3e (N=16), %.3e (N=32), order %.2f\n",
                    model == CollisionModel::MRT ? "MRT" : "BGK", e16, e32, order);
        EXPECT_LT(e32, 5e-3);
        EXPECT_GE(order, 1.8);
    }
}
