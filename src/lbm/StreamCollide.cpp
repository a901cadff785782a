// The hot loop, written once for any stencil L. One template per (stencil, model, forcing, stores);
// the inner loop runs along the contiguous axis (a 2D column, a 3D line along z) over two restrict
// base pointers and loop-invariant per-direction offsets (each direction's pull distance), so it is
// a plain stream of Q loads and Q stores per cell that the compiler vectorises. No branches on cell
// type: boundaries are ghost values.
#include <algorithm>
#include <array>
#include <cstddef>
#include <sstream>
#include <utility>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "lbdem/lbm/Collision.hpp"
#include "lbdem/lbm/Moments.hpp"

namespace lbdem {
namespace {

/// Calls f(std::integral_constant<int, I>) for I = 0 .. N-1, unrolled at compile time, so that
/// coefficients taken from constexpr tables with that index are constants (zero terms dropped).
template <int N, class F> [[gnu::always_inline]] inline void unroll(F&& f) {
    [&]<int... I>(std::integer_sequence<int, I...>) __attribute__((always_inline)) {
        (f(std::integral_constant<int, I>{}), ...);
    }
    (std::make_integer_sequence<int, N>{});
}

// D2Q9: the hand-unrolled Lallemand-Luo MRT and BGK of every 2D result (their bits).
template <CollisionModel M, bool Force>
[[gnu::always_inline]] inline void collideD2Q9(std::array<double, 9>& f, const CollisionParams& p) {
    const double rho = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8];
    const double jx = f[1] - f[3] + f[5] - f[6] - f[7] + f[8];
    const double jy = f[2] - f[4] + f[5] + f[6] - f[7] - f[8];
    const double invRho = 1.0 / rho;
    double fx = 0.0, fy = 0.0, ux, uy;
    if constexpr (Force) {
        fx = rho * p.gx;
        fy = rho * p.gy;
        ux = (jx + 0.5 * fx) * invRho;
        uy = (jy + 0.5 * fy) * invRho;
    } else {
        ux = jx * invRho;
        uy = jy * invRho;
    }
    const double uu = ux * ux + uy * uy;
    if constexpr (M == CollisionModel::MRT) {
        const double e = -4.0 * f[0] - (f[1] + f[2] + f[3] + f[4]) + 2.0 * (f[5] + f[6] + f[7] + f[8]);
        const double eps = 4.0 * f[0] - 2.0 * (f[1] + f[2] + f[3] + f[4]) + (f[5] + f[6] + f[7] + f[8]);
        const double qx = -2.0 * f[1] + 2.0 * f[3] + f[5] - f[6] - f[7] + f[8];
        const double qy = -2.0 * f[2] + 2.0 * f[4] + f[5] + f[6] - f[7] - f[8];
        const double pxx = f[1] - f[2] + f[3] - f[4];
        const double pxy = f[5] - f[6] + f[7] - f[8];
        // Delta = S (m - m_eq) - (1 - S/2) F_m, post-collision m* = m - Delta, f* = f - M^-1 Delta.
        double dE = p.sE * (e - rho * (-2.0 + 3.0 * uu));
        double dEps = p.sEps * (eps - rho * (1.0 - 3.0 * uu));
        double dQx = p.sQ * (qx + rho * ux);
        double dQy = p.sQ * (qy + rho * uy);
        double dXX = p.sNu * (pxx - rho * (ux * ux - uy * uy));
        double dXY = p.sNu * (pxy - rho * ux * uy);
        double dJx = 0.0, dJy = 0.0;
        if constexpr (Force) {
            const double uF = ux * fx + uy * fy;
            dE -= (1.0 - 0.5 * p.sE) * 6.0 * uF;
            dEps += (1.0 - 0.5 * p.sEps) * 6.0 * uF;
            dQx += (1.0 - 0.5 * p.sQ) * fx;
            dQy += (1.0 - 0.5 * p.sQ) * fy;
            dXX -= (1.0 - 0.5 * p.sNu) * 2.0 * (ux * fx - uy * fy);
            dXY -= (1.0 - 0.5 * p.sNu) * (ux * fy + uy * fx);
            dJx = -fx;
            dJy = -fy;
        }
        // M^-1 = M^T diag(1/9, 1/36, 1/36, 1/6, 1/12, 1/6, 1/12, 1/4, 1/4)
        const double aE = dE * (1.0 / 36.0), aEps = dEps * (1.0 / 36.0);
        const double aJx = dJx * (1.0 / 6.0), aJy = dJy * (1.0 / 6.0);
        const double aQx = dQx * (1.0 / 12.0), aQy = dQy * (1.0 / 12.0);
        const double aXX = dXX * 0.25, aXY = dXY * 0.25;
        const double axis = -aE - 2.0 * aEps;
        const double diag = 2.0 * aE + aEps;
        const double xs = aJx - 2.0 * aQx, ys = aJy - 2.0 * aQy;
        const double xd = aJx + aQx, yd = aJy + aQy;
        f[0] -= -4.0 * aE + 4.0 * aEps;
        f[1] -= axis + xs + aXX;
        f[2] -= axis + ys - aXX;
        f[3] -= axis - xs + aXX;
        f[4] -= axis - ys - aXX;
        f[5] -= diag + xd + yd + aXY;
        f[6] -= diag - xd + yd - aXY;
        f[7] -= diag - xd - yd + aXY;
        f[8] -= diag + xd - yd - aXY;
    } else {
        const double om = p.sNu;
        const double keep = 1.0 - om;
        const double r9 = rho * (1.0 / 9.0), r36 = rho * (1.0 / 36.0);
        const double base = 1.0 - 1.5 * uu;
        auto eq = [&](double wr, double cu) { return wr * (base + 3.0 * cu + 4.5 * cu * cu); };
        double F1 = 0, F2 = 0, F3 = 0, F4 = 0, F5 = 0, F6 = 0, F7 = 0, F8 = 0, F0 = 0;
        if constexpr (Force) {
            // F_i = (1 - om/2) w_i [3 (c_i - u) + 9 (c_i.u) c_i] . F
            const double k = 1.0 - 0.5 * om;
            const double uF = ux * fx + uy * fy;
            auto term = [&](double wi, int cxi, int cyi) {
                const double cu = cxi * ux + cyi * uy;
                const double cF = cxi * fx + cyi * fy;
                return k * wi * (3.0 * (cF - uF) + 9.0 * cu * cF);
            };
            F0 = k * (4.0 / 9.0) * (-3.0 * uF);
            F1 = term(1.0 / 9, 1, 0);
            F2 = term(1.0 / 9, 0, 1);
            F3 = term(1.0 / 9, -1, 0);
            F4 = term(1.0 / 9, 0, -1);
            F5 = term(1.0 / 36, 1, 1);
            F6 = term(1.0 / 36, -1, 1);
            F7 = term(1.0 / 36, -1, -1);
            F8 = term(1.0 / 36, 1, -1);
        }
        f[0] = keep * f[0] + om * rho * (4.0 / 9.0) * base + F0;
        f[1] = keep * f[1] + om * eq(r9, ux) + F1;
        f[2] = keep * f[2] + om * eq(r9, uy) + F2;
        f[3] = keep * f[3] + om * eq(r9, -ux) + F3;
        f[4] = keep * f[4] + om * eq(r9, -uy) + F4;
        f[5] = keep * f[5] + om * eq(r36, ux + uy) + F5;
        f[6] = keep * f[6] + om * eq(r36, -ux + uy) + F6;
        f[7] = keep * f[7] + om * eq(r36, -ux - uy) + F7;
        f[8] = keep * f[8] + om * eq(r36, ux - uy) + F8;
    }
}

// The generic MRT of a stencil with a MomentBasis (lbm/Moments.hpp). The rows of M are even or
// odd under c -> -c, so the moments are taken from the sums (even rows) and differences (odd rows)
// of opposite pairs and the update goes back the same way: half the products of M f.
template <class L> struct Pairs {
    static constexpr int P = (L::Q - 1) / 2;
    static constexpr std::array<int, P> first = [] {
        std::array<int, P> a{};
        int n = 0;
        for (int i = 1; i < L::Q; ++i)
            if (i < L::opp[i]) a[n++] = i;
        return a;
    }();
};

/// +1 for a row of M even under c -> -c, -1 for an odd one, 0 for neither.
template <class L> constexpr std::array<int, L::Q> parities() {
    using B = MomentBasis<L>;
    std::array<int, L::Q> s{};
    for (int k = 0; k < L::Q; ++k) {
        bool even = true, odd = true;
        for (int i = 0; i < L::Q; ++i) {
            even = even && B::M[k][L::opp[i]] == B::M[k][i];
            odd = odd && B::M[k][L::opp[i]] == -B::M[k][i];
        }
        s[k] = even ? 1 : odd ? -1 : 0;
    }
    return s;
}

template <class L> struct Basis {
    using B = MomentBasis<L>;
    static constexpr std::array<int, L::Q> parity = parities<L>();
    static constexpr std::array<int, L::Q> norm = rowNorms<B>();
    static constexpr bool valid = std::find(parity.begin(), parity.end(), 0) == parity.end();
};

template <class L, CollisionModel Model, bool Force>
[[gnu::always_inline]] inline void collideGeneric(std::array<double, L::Q>& f, const CollisionParams& p) {
    constexpr int Q = L::Q, D = L::D;
    using Pr = Pairs<L>;
    constexpr int P = Pr::P;
    // density and momentum
    double rho = f[0];
    unroll<Q - 1>([&](auto i) __attribute__((always_inline)) { rho += f[i + 1]; });
    std::array<double, D> j, u, F{};
    unroll<D>([&](auto d) __attribute__((always_inline)) {
        double s = -0.0;
        unroll<Q>([&](auto i) __attribute__((always_inline)) {
            constexpr int c = L::c[i][d];
            if constexpr (c == 1) s += f[i];
            if constexpr (c == -1) s -= f[i];
        });
        j[d] = s;
    });
    const double invRho = 1.0 / rho;
    if constexpr (Force) {
        const std::array<double, 3> g = {p.gx, p.gy, p.gz};
        for (int d = 0; d < D; ++d) {
            F[d] = rho * g[d];
            u[d] = (j[d] + 0.5 * F[d]) * invRho;
        }
    } else {
        for (int d = 0; d < D; ++d) u[d] = j[d] * invRho;
    }
    if constexpr (Model == CollisionModel::MRT) {
        using Bs = Basis<L>;
        using B = typename Bs::B;
        static_assert(Bs::valid, "every row of a moment basis is even or odd under c -> -c");
        std::array<double, P> sum, dif;
        unroll<P>([&](auto k) __attribute__((always_inline)) {
            constexpr int i = Pr::first[k];
            sum[k] = f[i] + f[L::opp[i]];
            dif[k] = f[i] - f[L::opp[i]];
        });
        std::array<double, Q> meq, fm{};
        B::equilibrium(rho, u, meq);
        if constexpr (Force) B::forcing(u, F, fm);
        // a_k = Delta_k / |row k|^2 with Delta = S (m - m_eq) - (1 - S/2) F_m (zero for rho; -F for j)
        std::array<double, Q> a;
        unroll<Q>([&](auto k) __attribute__((always_inline)) {
            constexpr MomentRate r = B::rate[k];
            if constexpr (r == MomentRate::Conserved) {
                if constexpr (Force && k != B::rhoRow)
                    a[k] = -fm[k] * (1.0 / Bs::norm[k]);
                else
                    a[k] = 0.0;
            } else {
                double m = -0.0;
                if constexpr (Bs::parity[k] == 1) {
                    if constexpr (B::M[k][0] != 0) m += B::M[k][0] * f[0];
                    unroll<P>([&](auto q) __attribute__((always_inline)) {
                        constexpr int c = B::M[k][Pr::first[q]];
                        if constexpr (c == 1)
                            m += sum[q];
                        else if constexpr (c == -1)
                            m -= sum[q];
                        else if constexpr (c != 0)
                            m += c * sum[q];
                    });
                } else {
                    unroll<P>([&](auto q) __attribute__((always_inline)) {
                        constexpr int c = B::M[k][Pr::first[q]];
                        if constexpr (c == 1)
                            m += dif[q];
                        else if constexpr (c == -1)
                            m -= dif[q];
                        else if constexpr (c != 0)
                            m += c * dif[q];
                    });
                }
                const double s = rateOf(r, p);
                double delta = s * (m - meq[k]);
                if constexpr (Force) delta -= (1.0 - 0.5 * s) * fm[k];
                a[k] = delta * (1.0 / Bs::norm[k]);
            }
        });
        // f -= M^T a, even and odd rows apart: f_i -= E + O, f_opp(i) -= E - O
        double e0 = -0.0;
        unroll<Q>([&](auto k) __attribute__((always_inline)) {
            constexpr int c = B::M[k][0];
            if constexpr (B::rate[k] != MomentRate::Conserved || (Force && k != B::rhoRow))
                if constexpr (c != 0) e0 += c * a[k];
        });
        f[0] -= e0;
        unroll<P>([&](auto q) __attribute__((always_inline)) {
            constexpr int i = Pr::first[q];
            double E = -0.0, O = -0.0;
            unroll<Q>([&](auto k) __attribute__((always_inline)) {
                constexpr int c = B::M[k][i];
                if constexpr (B::rate[k] != MomentRate::Conserved || (Force && k != B::rhoRow)) {
                    double& t = Bs::parity[k] == 1 ? E : O;
                    if constexpr (c == 1)
                        t += a[k];
                    else if constexpr (c == -1)
                        t -= a[k];
                    else if constexpr (c != 0)
                        t += c * a[k];
                }
            });
            f[i] -= E + O;
            f[L::opp[i]] -= E - O;
        });
    } else {
        const double om = p.sNu;
        const double keep = 1.0 - om;
        double uu = u[0] * u[0];
        for (int d = 1; d < D; ++d) uu += u[d] * u[d];
        const double base = 1.0 - 1.5 * uu;
        double uF = 0.0;
        if constexpr (Force)
            for (int d = 0; d < D; ++d) uF += u[d] * F[d];
        const double k = 1.0 - 0.5 * om;
        unroll<Q>([&](auto i) __attribute__((always_inline)) {
            double cu = -0.0, cF = -0.0;
            unroll<D>([&](auto d) __attribute__((always_inline)) {
                constexpr int c = L::c[i][d];
                if constexpr (c == 1) {
                    cu += u[d];
                    cF += F[d];
                } else if constexpr (c == -1) {
                    cu -= u[d];
                    cF -= F[d];
                }
            });
            const double wr = L::w[i] * rho;
            double v = keep * f[i] + om * wr * (base + 3.0 * cu + 4.5 * cu * cu);
            // F_i = (1 - om/2) w_i [3 (c_i - u) + 9 (c_i.u) c_i] . F
            if constexpr (Force) v += k * L::w[i] * (3.0 * (cF - uF) + 9.0 * cu * cF);
            f[i] = v;
        });
    }
}

// D3Q19 MRT unrolled by hand: the generic product's arithmetic regrouped with the basis's structure
// (the rows of e and eps are constant over axes and over diagonals, q = j - 5 d_axis, the
// back-transform of a pair shares its terms with the others), about half the operations and live
// values of the generic code. tests/unit/TestStencils.cpp checks it against the dense M^-1 S M.
template <bool Force>
[[gnu::always_inline]] inline void collideD3Q19Mrt(std::array<double, 19>& f, const CollisionParams& p) {
    // opposite pairs: sums s and differences d (first minus second)
    const double sX = f[1] + f[2], dX = f[1] - f[2], sY = f[3] + f[4], dY = f[3] - f[4];
    const double sZ = f[5] + f[6], dZ = f[5] - f[6];
    const double sA = f[7] + f[10], dA = f[7] - f[10], sB = f[8] + f[9], dB = f[8] - f[9];
    const double sC = f[11] + f[14], dC = f[11] - f[14], sD = f[12] + f[13], dD = f[12] - f[13];
    const double sE = f[15] + f[18], dE = f[15] - f[18], sF = f[16] + f[17], dF = f[16] - f[17];
    const double axes = sX + sY + sZ, diags = (sA + sB) + (sC + sD) + (sE + sF);
    const double rho = f[0] + axes + diags;
    const double jx = dX + dA - dB + dC - dD, jy = dY + dA + dB + dE - dF, jz = dZ + dC + dD + dE + dF;
    const double invRho = 1.0 / rho;
    double Fx = 0.0, Fy = 0.0, Fz = 0.0, ux, uy, uz;
    if constexpr (Force) {
        Fx = rho * p.gx;
        Fy = rho * p.gy;
        Fz = rho * p.gz;
        ux = (jx + 0.5 * Fx) * invRho;
        uy = (jy + 0.5 * Fy) * invRho;
        uz = (jz + 0.5 * Fz) * invRho;
    } else {
        ux = jx * invRho;
        uy = jy * invRho;
        uz = jz * invRho;
    }
    const double xx = ux * ux, yy = uy * uy, zz = uz * uz, uu = xx + yy + zz;
    // the non-conserved moments
    const double e = -30.0 * f[0] - 11.0 * axes + 8.0 * diags;
    const double eps = 12.0 * f[0] - 4.0 * axes + diags;
    const double qx = jx - 5.0 * dX, qy = jy - 5.0 * dY, qz = jz - 5.0 * dZ;
    const double sAB = sA + sB, sCD = sC + sD, sEF = sE + sF;
    const double pxx = 2.0 * sX - sY - sZ + sAB + sCD - 2.0 * sEF;
    const double pixx = -4.0 * sX + 2.0 * (sY + sZ) + sAB + sCD - 2.0 * sEF;
    const double pww = sY - sZ + sAB - sCD;
    const double piww = -2.0 * sY + 2.0 * sZ + sAB - sCD;
    const double pxy = sA - sB, pxz = sC - sD, pyz = sE - sF;
    const double mx = dA - dB - dC + dD, my = -dA - dB + dE - dF, mz = dC + dD - dE - dF;
    // Delta = S (m - m_eq) - (1 - S/2) F_m, divided by |row|^2 (M^-1 = M^T diag(1 / |row|^2))
    const double eqXX = rho * (3.0 * xx - uu), eqWW = rho * (yy - zz);
    double aE = p.sE * (e - rho * (-11.0 + 19.0 * uu)), aEps = p.sEps * (eps - rho * (3.0 - 5.5 * uu));
    double aQx = p.sQ * (qx + (2.0 / 3.0) * rho * ux), aQy = p.sQ * (qy + (2.0 / 3.0) * rho * uy);
    double aQz = p.sQ * (qz + (2.0 / 3.0) * rho * uz);
    double aXX = p.sNu * (pxx - eqXX), aIXX = p.sPi * (pixx + 0.5 * eqXX);
    double aWW = p.sNu * (pww - eqWW), aIWW = p.sPi * (piww + 0.5 * eqWW);
    double aXY = p.sNu * (pxy - rho * ux * uy), aXZ = p.sNu * (pxz - rho * ux * uz);
    double aYZ = p.sNu * (pyz - rho * uy * uz);
    const double aMx = p.sM * mx * (1.0 / 8.0), aMy = p.sM * my * (1.0 / 8.0), aMz = p.sM * mz * (1.0 / 8.0);
    double aJx = 0.0, aJy = 0.0, aJz = 0.0;
    if constexpr (Force) {
        const double xF = ux * Fx, yF = uy * Fy, zF = uz * Fz, uF = xF + yF + zF;
        const double fXX = 2.0 * (3.0 * xF - uF), fWW = 2.0 * (yF - zF);
        aE -= (1.0 - 0.5 * p.sE) * 38.0 * uF;
        aEps += (1.0 - 0.5 * p.sEps) * 11.0 * uF;
        aQx += (1.0 - 0.5 * p.sQ) * (2.0 / 3.0) * Fx;
        aQy += (1.0 - 0.5 * p.sQ) * (2.0 / 3.0) * Fy;
        aQz += (1.0 - 0.5 * p.sQ) * (2.0 / 3.0) * Fz;
        aXX -= (1.0 - 0.5 * p.sNu) * fXX;
        aIXX += (1.0 - 0.5 * p.sPi) * 0.5 * fXX;
        aWW -= (1.0 - 0.5 * p.sNu) * fWW;
        aIWW += (1.0 - 0.5 * p.sPi) * 0.5 * fWW;
        aXY -= (1.0 - 0.5 * p.sNu) * (ux * Fy + uy * Fx);
        aXZ -= (1.0 - 0.5 * p.sNu) * (ux * Fz + uz * Fx);
        aYZ -= (1.0 - 0.5 * p.sNu) * (uy * Fz + uz * Fy);
        aJx = -Fx * (1.0 / 10.0);
        aJy = -Fy * (1.0 / 10.0);
        aJz = -Fz * (1.0 / 10.0);
    }
    aE *= 1.0 / 2394.0;
    aEps *= 1.0 / 252.0;
    aQx *= 1.0 / 40.0;
    aQy *= 1.0 / 40.0;
    aQz *= 1.0 / 40.0;
    aXX *= 1.0 / 36.0;
    aIXX *= 1.0 / 72.0;
    aWW *= 1.0 / 12.0;
    aIWW *= 1.0 / 24.0;
    aXY *= 0.25;
    aXZ *= 0.25;
    aYZ *= 0.25;
    // f -= M^T a: the rest cell, then each pair i / opp(i) as E + O and E - O
    f[0] -= -30.0 * aE + 12.0 * aEps;
    const double baseAx = -11.0 * aE - 4.0 * aEps, baseDg = 8.0 * aE + aEps;
    const double tYZ = 2.0 * aIXX - aXX, w = aWW - 2.0 * aIWW;
    auto pair = [&](int i, int o, double E, double O) __attribute__((always_inline)) {
        f[i] -= E + O;
        f[o] -= E - O;
    };
    pair(1, 2, baseAx - 2.0 * tYZ, aJx - 4.0 * aQx);
    pair(3, 4, baseAx + tYZ + w, aJy - 4.0 * aQy);
    pair(5, 6, baseAx + tYZ - w, aJz - 4.0 * aQz);
    const double P = aXX + aIXX, W = aWW + aIWW;
    const double Qx = aJx + aQx, Qy = aJy + aQy, Qz = aJz + aQz;
    const double dgXY = baseDg + P + W, dgXZ = baseDg + P - W, dgYZ = baseDg - 2.0 * P;
    pair(7, 10, dgXY + aXY, Qx + Qy + aMx - aMy);
    pair(8, 9, dgXY - aXY, -Qx + Qy - aMx - aMy);
    pair(11, 14, dgXZ + aXZ, Qx + Qz - aMx + aMz);
    pair(12, 13, dgXZ - aXZ, -Qx + Qz + aMx + aMz);
    pair(15, 18, dgYZ + aYZ, Qy + Qz + aMy - aMz);
    pair(16, 17, dgYZ - aYZ, -Qy + Qz - aMy - aMz);
}

template <class L, CollisionModel M, bool Force>
[[gnu::always_inline]] inline void collide(std::array<double, L::Q>& f, const CollisionParams& p) {
    if constexpr (std::is_same_v<L, D2Q9>)
        collideD2Q9<M, Force>(f, p);
    else if constexpr (std::is_same_v<L, D3Q19> && M == CollisionModel::MRT)
        collideD3Q19Mrt<Force>(f, p);
    else
        collideGeneric<L, M, Force>(f, p);
}

/// One line of n cells: dst[d + k * dstPlane + y] = collide(src[o_k + y]) for k < Q.
template <class L, CollisionModel M, bool Force>
void lineKernel(const double* __restrict src, const std::array<std::ptrdiff_t, L::Q>& srcOffset,
                double* __restrict dst, std::ptrdiff_t dstPlane, int n, const CollisionParams& p) {
    const CollisionParams q = p; // local copies: no aliasing with the stores
    const std::array<std::ptrdiff_t, L::Q> o = srcOffset;
#pragma GCC ivdep
    for (int y = 0; y < n; ++y) {
        std::array<double, L::Q> f;
        unroll<L::Q>([&](auto k) __attribute__((always_inline)) { f[k] = src[o[k] + y]; });
        collide<L, M, Force>(f, q);
        unroll<L::Q>([&](auto k) __attribute__((always_inline)) { dst[k * dstPlane + y] = f[k]; });
    }
}

// Non-temporal stores: the Q lines a kernel call writes go to memory without first being read
// into the cache (no write-allocate), which is a third of the traffic of a pull update whose
// fields are far larger than the cache. The kernel writes blocks of kChunk cells into a small
// buffer that stays in L1, then the buffer is streamed out; the arithmetic is the kernel's own, so
// no bit changes. The unaligned head and the tail of a line are written by the kernel directly.
constexpr int kChunk = 256;
constexpr int kLine = 8; // doubles per 64-byte line

inline void streamOut(double* __restrict d, const double* __restrict s, int n) {
#if defined(__AVX512F__)
    for (int k = 0; k < n; k += 8) _mm512_stream_pd(d + k, _mm512_load_pd(s + k));
#elif defined(__AVX__)
    for (int k = 0; k < n; k += 4) _mm256_stream_pd(d + k, _mm256_load_pd(s + k));
#elif defined(__SSE2__)
    for (int k = 0; k < n; k += 2) _mm_stream_pd(d + k, _mm_load_pd(s + k));
#else
    for (int k = 0; k < n; ++k) d[k] = s[k];
#endif
}

/// The lines of x in [x0, x1): 2D one column per x, 3D one z line per (x, y).
template <class L, CollisionModel M, bool Force, bool Streaming>
void streamCollide(const PopulationField<L>& src, PopulationField<L>& dst, int x0, int x1,
                   const CollisionParams& p) {
    constexpr int Q = L::Q, D = L::D;
    const int n = src.n(D - 1); // cells per line
    const std::ptrdiff_t plane = static_cast<std::ptrdiff_t>(src.plane());
    // pull from x - c_i: direction k's line starts -(c_k . stride) from the cell, in array k
    std::array<std::ptrdiff_t, Q> pull;
    for (int k = 0; k < Q; ++k) {
        std::ptrdiff_t off = k * plane;
        for (int d = 0; d < D; ++d) off -= static_cast<std::ptrdiff_t>(L::c[k][d]) * src.stride(d);
        pull[k] = off;
    }
    alignas(64) static thread_local double buffer[Q][kChunk];
    const int lines = D == 3 ? src.n(1) : 1;
    for (int x = x0; x < x1; ++x)
        for (int l = 0; l < lines; ++l) {
            const int i = x * src.stride(0) + (D == 3 ? l * src.stride(1) : 0) +
                          src.index(typename PopulationField<L>::Extent{});
            const double* s = src.data() + i;
            double* d = dst.data() + i;
            auto direct = [&](int y0, int y1) {
                if (y1 > y0) lineKernel<L, M, Force>(s + y0, pull, d + y0, plane, y1 - y0, p);
            };
            if constexpr (!Streaming) {
                direct(0, n);
            } else {
                // every direction's array is 64-byte aligned and as long, so one head fits all Q
                const int head = std::min(n, (kLine - i % kLine) % kLine);
                const int body = head + (n - head) / kLine * kLine;
                direct(0, head);
                for (int y = head; y < body; y += kChunk) {
                    const int m = std::min(kChunk, body - y);
                    lineKernel<L, M, Force>(s + y, pull, buffer[0], kChunk, m, p);
                    for (int k = 0; k < Q; ++k) streamOut(d + k * plane + y, buffer[k], m);
                }
                direct(body, n);
            }
        }
#if defined(__SSE2__)
    if constexpr (Streaming) _mm_sfence(); // the streamed lines are visible before anything reads them
#endif
}

} // namespace

const char* name(StoreMode m) {
    return m == StoreMode::Streaming ? "stream" : m == StoreMode::Cached ? "cache" : "auto";
}

template <class L> StreamCollideFn<L> selectStreamCollide(const CollisionParams& p, StoreMode stores) {
    using enum CollisionModel;
    if (stores == StoreMode::Streaming) {
        if (p.model == MRT)
            return p.forcing() ? &streamCollide<L, MRT, true, true> : &streamCollide<L, MRT, false, true>;
        return p.forcing() ? &streamCollide<L, BGK, true, true> : &streamCollide<L, BGK, false, true>;
    }
    if (p.model == MRT)
        return p.forcing() ? &streamCollide<L, MRT, true, false> : &streamCollide<L, MRT, false, false>;
    return p.forcing() ? &streamCollide<L, BGK, true, false> : &streamCollide<L, BGK, false, false>;
}

template <class L> void collideCellGeneric(double* f, const CollisionParams& p) {
    std::array<double, L::Q> c;
    std::copy(f, f + L::Q, c.begin());
    if (p.forcing())
        collideGeneric<L, CollisionModel::MRT, true>(c, p);
    else
        collideGeneric<L, CollisionModel::MRT, false>(c, p);
    std::copy(c.begin(), c.end(), f);
}

template <class L> void collideCell(double* f, const CollisionParams& p) {
    std::array<double, L::Q> c;
    std::copy(f, f + L::Q, c.begin());
    using enum CollisionModel;
    if (p.model == MRT) {
        if (p.forcing())
            collide<L, MRT, true>(c, p);
        else
            collide<L, MRT, false>(c, p);
    } else {
        if (p.forcing())
            collide<L, BGK, true>(c, p);
        else
            collide<L, BGK, false>(c, p);
    }
    std::copy(c.begin(), c.end(), f);
}

std::string describe(const CollisionParams& p, int dimension) {
    std::ostringstream s;
    if (p.model == CollisionModel::MRT) {
        s << "MRT (s_nu=" << p.sNu << ", s_e=" << p.sE << ", s_eps=" << p.sEps << ", s_q=" << p.sQ;
        if (dimension == 3) s << ", s_pi=" << p.sPi << ", s_m=" << p.sM;
        s << ")";
    } else {
        s << "BGK (omega=" << p.sNu << ")";
    }
    if (p.forcing()) s << " + Guo forcing";
    return s.str();
}

// The stencils the fluid is built for (Stencil.hpp).
template StreamCollideFn<D2Q9> selectStreamCollide<D2Q9>(const CollisionParams&, StoreMode);
template StreamCollideFn<D3Q19> selectStreamCollide<D3Q19>(const CollisionParams&, StoreMode);
template void collideCell<D2Q9>(double*, const CollisionParams&);
template void collideCell<D3Q19>(double*, const CollisionParams&);
template void collideCellGeneric<D3Q19>(double*, const CollisionParams&);

} // namespace lbdem
