// The hot loop. One template per (model, forcing) pair; the y loop runs over restrict pointers
// pre-offset by each direction's pull distance, so it is a plain stream of 9 loads and 9 stores
// per cell that the compiler vectorises. No branches on cell type: boundaries are ghost values.
#include <sstream>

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

template <CollisionModel M, bool Force>
void streamCollide(const PopulationField& src, PopulationField& dst, int x0, int x1,
                   const CollisionParams& p) {
    const int S = src.stride();
    const int ny = src.ny();
    for (int x = x0; x < x1; ++x) {
        const int i = src.index(x, 0);
        // pull from x - c_i: offset = -(cx * S + cy)
        columnKernel<M, Force>(src.dir(0) + i, src.dir(1) + i - S, src.dir(2) + i - 1, src.dir(3) + i + S,
                               src.dir(4) + i + 1, src.dir(5) + i - S - 1, src.dir(6) + i + S - 1,
                               src.dir(7) + i + S + 1, src.dir(8) + i - S + 1, dst.dir(0) + i, dst.dir(1) + i,
                               dst.dir(2) + i, dst.dir(3) + i, dst.dir(4) + i, dst.dir(5) + i, dst.dir(6) + i,
                               dst.dir(7) + i, dst.dir(8) + i, ny, p);
    }
}

} // namespace

StreamCollideFn selectStreamCollide(const CollisionParams& p) {
    if (p.model == CollisionModel::MRT)
        return p.forcing() ? &streamCollide<CollisionModel::MRT, true>
                           : &streamCollide<CollisionModel::MRT, false>;
    return p.forcing() ? &streamCollide<CollisionModel::BGK, true>
                       : &streamCollide<CollisionModel::BGK, false>;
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
