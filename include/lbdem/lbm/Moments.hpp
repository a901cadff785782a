// The MRT moment basis of a stencil: the rows of M (integer polynomials of the velocities), which
// rate relaxes each row, its equilibrium and the Guo forcing term in moment space. The generic MRT
// collision (src/lbm/StreamCollide.cpp) needs nothing else from a stencil.
//
// D3Q19: d'Humieres, Ginzburg, Krafczyk, Lallemand & Luo (2002), Phil. Trans. R. Soc. A 360, 437,
// rows in their order: rho, e, eps, j_x, q_x, j_y, q_y, j_z, q_z, 3p_xx, 3pi_xx, p_ww, pi_ww, p_xy,
// p_yz, p_xz, m_x, m_y, m_z. The rows are orthogonal, so M^-1 = M^T diag(1 / |row|^2). Equilibria
// in the compressible form (j = rho u), which are exactly the moments of the second-order
// equilibrium of Stencil.hpp (tests/unit/TestStencils.cpp): e = rho (-11 + 19 u^2),
// eps = rho (3 - 11/2 u^2), q = -2/3 j, 3p_xx = rho (3 u_x^2 - u^2), 3pi_xx = -3p_xx / 2,
// p_ww = rho (u_y^2 - u_z^2), pi_ww = -p_ww / 2, p_ab = rho u_a u_b, m = 0.
// The forcing moments are the equilibrium's derivative along the force (Guo, Zheng & Shi 2002 in
// moment space): for the quadratic terms rho u_a u_b -> u_a F_b + u_b F_a.
// D2Q9 keeps its hand-unrolled MRT (Lallemand & Luo 2000), the bits of every 2D result; it has no
// entry here.
#pragma once

#include <array>

#include "lbdem/lbm/Collision.hpp"
#include "lbdem/lbm/Stencil.hpp"

namespace lbdem {

/// Which relaxation rate a moment takes (CollisionParams): conserved moments are not relaxed.
/// (s_e, s_eps, s_q, s_nu, s_pi, s_m of d'Humieres et al.; D2Q9 has no pi and m moments.)
enum class MomentRate { Conserved, E, Eps, Q, Nu, Pi, M };

namespace detail {
/// The rows of the D3Q19 basis as polynomials of the velocity (d'Humieres et al. 2002, eq. 2.1).
constexpr std::array<std::array<int, 19>, 19> d3q19Basis() {
    constexpr int Q = 19;
    std::array<std::array<int, 19>, 19> m{};
    for (int i = 0; i < Q; ++i) {
        const int x = D3Q19::c[i][0], y = D3Q19::c[i][1], z = D3Q19::c[i][2];
        const int c2 = x * x + y * y + z * z;
        m[0][i] = 1;
        m[1][i] = 19 * c2 - 30;
        m[2][i] = (21 * c2 * c2 - 53 * c2 + 24) / 2;
        m[3][i] = x;
        m[4][i] = (5 * c2 - 9) * x;
        m[5][i] = y;
        m[6][i] = (5 * c2 - 9) * y;
        m[7][i] = z;
        m[8][i] = (5 * c2 - 9) * z;
        m[9][i] = 3 * x * x - c2;
        m[10][i] = (3 * c2 - 5) * (3 * x * x - c2);
        m[11][i] = y * y - z * z;
        m[12][i] = (3 * c2 - 5) * (y * y - z * z);
        m[13][i] = x * y;
        m[14][i] = y * z;
        m[15][i] = x * z;
        m[16][i] = (y * y - z * z) * x;
        m[17][i] = (z * z - x * x) * y;
        m[18][i] = (x * x - y * y) * z;
    }
    return m;
}
} // namespace detail

/// The rate of a moment that relaxes (Conserved gives 0: such a moment is not relaxed).
[[gnu::always_inline]] inline double rateOf(MomentRate r, const CollisionParams& p) {
    switch (r) {
    case MomentRate::E:
        return p.sE;
    case MomentRate::Eps:
        return p.sEps;
    case MomentRate::Q:
        return p.sQ;
    case MomentRate::Nu:
        return p.sNu;
    case MomentRate::Pi:
        return p.sPi;
    case MomentRate::M:
        return p.sM;
    case MomentRate::Conserved:
        break;
    }
    return 0.0;
}

template <class L> struct MomentBasis;

template <> struct MomentBasis<D3Q19> {
    static constexpr int Q = D3Q19::Q;
    using Row = std::array<int, Q>;

    static constexpr std::array<Row, Q> M = detail::d3q19Basis();

    using R = MomentRate;
    static constexpr std::array<R, Q> rate = {
        R::Conserved, R::E,  R::Eps, R::Conserved, R::Q,  R::Conserved, R::Q, R::Conserved, R::Q, R::Nu,
        R::Pi,        R::Nu, R::Pi,  R::Nu,        R::Nu, R::Nu,        R::M, R::M,         R::M};
    /// The rows of the density and of the momentum components.
    static constexpr int rhoRow = 0;
    static constexpr std::array<int, 3> jRow = {3, 5, 7};

    /// Equilibrium moments at density rho and velocity u (rows of M, in order).
    static void equilibrium(double rho, const std::array<double, 3>& u, std::array<double, Q>& m) {
        const double xx = u[0] * u[0], yy = u[1] * u[1], zz = u[2] * u[2];
        const double uu = xx + yy + zz;
        const double pxx = rho * (3.0 * xx - uu), pww = rho * (yy - zz);
        m[0] = rho;
        m[1] = rho * (-11.0 + 19.0 * uu);
        m[2] = rho * (3.0 - 5.5 * uu);
        m[3] = rho * u[0];
        m[4] = (-2.0 / 3.0) * rho * u[0];
        m[5] = rho * u[1];
        m[6] = (-2.0 / 3.0) * rho * u[1];
        m[7] = rho * u[2];
        m[8] = (-2.0 / 3.0) * rho * u[2];
        m[9] = pxx;
        m[10] = -0.5 * pxx;
        m[11] = pww;
        m[12] = -0.5 * pww;
        m[13] = rho * u[0] * u[1];
        m[14] = rho * u[1] * u[2];
        m[15] = rho * u[0] * u[2];
        m[16] = m[17] = m[18] = 0.0;
    }

    /// The forcing term in moment space for the force density F at velocity u (rows of M).
    static void forcing(const std::array<double, 3>& u, const std::array<double, 3>& F,
                        std::array<double, Q>& m) {
        const double xF = u[0] * F[0], yF = u[1] * F[1], zF = u[2] * F[2];
        const double uF = xF + yF + zF;
        const double pxx = 2.0 * (3.0 * xF - uF), pww = 2.0 * (yF - zF);
        m[0] = 0.0;
        m[1] = 38.0 * uF;
        m[2] = -11.0 * uF;
        m[3] = F[0];
        m[4] = (-2.0 / 3.0) * F[0];
        m[5] = F[1];
        m[6] = (-2.0 / 3.0) * F[1];
        m[7] = F[2];
        m[8] = (-2.0 / 3.0) * F[2];
        m[9] = pxx;
        m[10] = -0.5 * pxx;
        m[11] = pww;
        m[12] = -0.5 * pww;
        m[13] = u[0] * F[1] + u[1] * F[0];
        m[14] = u[1] * F[2] + u[2] * F[1];
        m[15] = u[0] * F[2] + u[2] * F[0];
        m[16] = m[17] = m[18] = 0.0;
    }
};

/// |row k|^2 of a basis: M^-1 = M^T diag(1 / norm).
template <class B> constexpr std::array<int, B::Q> rowNorms() {
    std::array<int, B::Q> n{};
    for (int k = 0; k < B::Q; ++k)
        for (int i = 0; i < B::Q; ++i) n[k] += B::M[k][i] * B::M[k][i];
    return n;
}

} // namespace lbdem
