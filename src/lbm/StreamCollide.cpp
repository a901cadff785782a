// The hot loop. One template per (model, forcing) pair; the y loop runs over restrict pointers
// pre-offset by each direction's pull distance, so it is a plain stream of 9 loads and 9 stores
// per cell that the compiler vectorises. No branches on cell type: boundaries are ghost values.
#include <algorithm>
#include <sstream>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "lbdem/lbm/Collision.hpp"

namespace lbdem {
namespace {

struct Cell {
    double f0, f1, f2, f3, f4, f5, f6, f7, f8;
};

template <CollisionModel M, bool Force> inline void collide(Cell& c, const CollisionParams& p) {
    const double rho = c.f0 + c.f1 + c.f2 + c.f3 + c.f4 + c.f5 + c.f6 + c.f7 + c.f8;
    const double jx = c.f1 - c.f3 + c.f5 - c.f6 - c.f7 + c.f8;
    const double jy = c.f2 - c.f4 + c.f5 + c.f6 - c.f7 - c.f8;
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
        const double e = -4.0 * c.f0 - (c.f1 + c.f2 + c.f3 + c.f4) + 2.0 * (c.f5 + c.f6 + c.f7 + c.f8);
        const double eps = 4.0 * c.f0 - 2.0 * (c.f1 + c.f2 + c.f3 + c.f4) + (c.f5 + c.f6 + c.f7 + c.f8);
        const double qx = -2.0 * c.f1 + 2.0 * c.f3 + c.f5 - c.f6 - c.f7 + c.f8;
        const double qy = -2.0 * c.f2 + 2.0 * c.f4 + c.f5 + c.f6 - c.f7 - c.f8;
        const double pxx = c.f1 - c.f2 + c.f3 - c.f4;
        const double pxy = c.f5 - c.f6 + c.f7 - c.f8;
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
        c.f0 -= -4.0 * aE + 4.0 * aEps;
        c.f1 -= axis + xs + aXX;
        c.f2 -= axis + ys - aXX;
        c.f3 -= axis - xs + aXX;
        c.f4 -= axis - ys - aXX;
        c.f5 -= diag + xd + yd + aXY;
        c.f6 -= diag - xd + yd - aXY;
        c.f7 -= diag - xd - yd + aXY;
        c.f8 -= diag + xd - yd - aXY;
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
        c.f0 = keep * c.f0 + om * rho * (4.0 / 9.0) * base + F0;
        c.f1 = keep * c.f1 + om * eq(r9, ux) + F1;
        c.f2 = keep * c.f2 + om * eq(r9, uy) + F2;
        c.f3 = keep * c.f3 + om * eq(r9, -ux) + F3;
        c.f4 = keep * c.f4 + om * eq(r9, -uy) + F4;
        c.f5 = keep * c.f5 + om * eq(r36, ux + uy) + F5;
        c.f6 = keep * c.f6 + om * eq(r36, -ux + uy) + F6;
        c.f7 = keep * c.f7 + om * eq(r36, -ux - uy) + F7;
        c.f8 = keep * c.f8 + om * eq(r36, ux - uy) + F8;
    }
}

template <CollisionModel M, bool Force>
void columnKernel(const double* __restrict s0, const double* __restrict s1, const double* __restrict s2,
                  const double* __restrict s3, const double* __restrict s4, const double* __restrict s5,
                  const double* __restrict s6, const double* __restrict s7, const double* __restrict s8,
                  double* __restrict d0, double* __restrict d1, double* __restrict d2, double* __restrict d3,
                  double* __restrict d4, double* __restrict d5, double* __restrict d6, double* __restrict d7,
                  double* __restrict d8, int n, const CollisionParams& p) {
    const CollisionParams q = p; // local copy: no aliasing with the stores
#pragma GCC ivdep
    for (int y = 0; y < n; ++y) {
        Cell c{s0[y], s1[y], s2[y], s3[y], s4[y], s5[y], s6[y], s7[y], s8[y]};
        collide<M, Force>(c, q);
        d0[y] = c.f0;
        d1[y] = c.f1;
        d2[y] = c.f2;
        d3[y] = c.f3;
        d4[y] = c.f4;
        d5[y] = c.f5;
        d6[y] = c.f6;
        d7[y] = c.f7;
        d8[y] = c.f8;
    }
}

// Non-temporal stores: the nine columns a kernel call writes go to memory without first being
// read into the cache (no write-allocate), which is a third of the traffic of a pull update whose
// fields are far larger than the cache. The kernel writes blocks of kChunk cells into a small
// buffer that stays in L1, then the buffer is streamed out; the arithmetic is the kernel's own, so
// no bit changes. The unaligned head and the tail of a column are written by the kernel directly.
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

template <CollisionModel M, bool Force, bool Streaming>
void streamCollide(const PopulationField& src, PopulationField& dst, int x0, int x1,
                   const CollisionParams& p) {
    const int S = src.stride();
    const int ny = src.ny();
    alignas(64) static thread_local double buffer[d2q9::Q][kChunk];
    for (int x = x0; x < x1; ++x) {
        const int i = src.index(x, 0);
        // pull from x - c_i: offset = -(cx * S + cy)
        const double* s[9] = {src.dir(0) + i,         src.dir(1) + i - S,     src.dir(2) + i - 1,
                              src.dir(3) + i + S,     src.dir(4) + i + 1,     src.dir(5) + i - S - 1,
                              src.dir(6) + i + S - 1, src.dir(7) + i + S + 1, src.dir(8) + i - S + 1};
        double* d[9] = {dst.dir(0) + i, dst.dir(1) + i, dst.dir(2) + i, dst.dir(3) + i, dst.dir(4) + i,
                        dst.dir(5) + i, dst.dir(6) + i, dst.dir(7) + i, dst.dir(8) + i};
        auto direct = [&](int y0, int y1) {
            columnKernel<M, Force>(s[0] + y0, s[1] + y0, s[2] + y0, s[3] + y0, s[4] + y0, s[5] + y0,
                                   s[6] + y0, s[7] + y0, s[8] + y0, d[0] + y0, d[1] + y0, d[2] + y0,
                                   d[3] + y0, d[4] + y0, d[5] + y0, d[6] + y0, d[7] + y0, d[8] + y0, y1 - y0,
                                   p);
        };
        if constexpr (!Streaming) {
            direct(0, ny);
        } else {
            // every direction's array is 64-byte aligned and as long, so one head fits all nine
            const int head = std::min(ny, (kLine - i % kLine) % kLine);
            const int body = head + (ny - head) / kLine * kLine;
            direct(0, head);
            for (int y = head; y < body; y += kChunk) {
                const int n = std::min(kChunk, body - y);
                columnKernel<M, Force>(s[0] + y, s[1] + y, s[2] + y, s[3] + y, s[4] + y, s[5] + y, s[6] + y,
                                       s[7] + y, s[8] + y, buffer[0], buffer[1], buffer[2], buffer[3],
                                       buffer[4], buffer[5], buffer[6], buffer[7], buffer[8], n, p);
                for (int k = 0; k < d2q9::Q; ++k) streamOut(d[k] + y, buffer[k], n);
            }
            direct(body, ny);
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

StreamCollideFn selectStreamCollide(const CollisionParams& p, StoreMode stores) {
    using enum CollisionModel;
    if (stores == StoreMode::Streaming) {
        if (p.model == MRT)
            return p.forcing() ? &streamCollide<MRT, true, true> : &streamCollide<MRT, false, true>;
        return p.forcing() ? &streamCollide<BGK, true, true> : &streamCollide<BGK, false, true>;
    }
    if (p.model == MRT)
        return p.forcing() ? &streamCollide<MRT, true, false> : &streamCollide<MRT, false, false>;
    return p.forcing() ? &streamCollide<BGK, true, false> : &streamCollide<BGK, false, false>;
}

void collideCell(double f[9], const CollisionParams& p) {
    Cell c{f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8]};
    if (p.model == CollisionModel::MRT) {
        if (p.forcing())
            collide<CollisionModel::MRT, true>(c, p);
        else
            collide<CollisionModel::MRT, false>(c, p);
    } else {
        if (p.forcing())
            collide<CollisionModel::BGK, true>(c, p);
        else
            collide<CollisionModel::BGK, false>(c, p);
    }
    const double out[9] = {c.f0, c.f1, c.f2, c.f3, c.f4, c.f5, c.f6, c.f7, c.f8};
    for (int i = 0; i < 9; ++i) f[i] = out[i];
}

std::string describe(const CollisionParams& p) {
    std::ostringstream s;
    if (p.model == CollisionModel::MRT)
        s << "MRT (s_nu=" << p.sNu << ", s_e=" << p.sE << ", s_eps=" << p.sEps << ", s_q=" << p.sQ << ")";
    else
        s << "BGK (omega=" << p.sNu << ")";
    if (p.forcing()) s << " + Guo forcing";
    return s.str();
}

} // namespace lbdem
