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

template <class L, CollisionModel M, bool Force>
[[gnu::always_inline]] inline void collide(std::array<double, L::Q>& f, const CollisionParams& p) {
    if constexpr (std::is_same_v<L, D2Q9>)
        collideD2Q9<M, Force>(f, p);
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

} // namespace lbdem
