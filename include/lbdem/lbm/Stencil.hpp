// The lattice stencils: velocity sets, weights and opposites (lattice units, c_s^2 = 1/3), one
// descriptor per stencil. A descriptor is the compile-time parameter through which the dimension
// enters the fluid: D (dimensions), Q (velocities), c[i][d], w[i], opp[i], and its name. Its MRT
// moment basis is in lbm/Moments.hpp; everything else (fields, the update, the boundaries, the
// halo) is written once for any descriptor. How to add one: docs/architecture.md, "Where the
// dimension enters".
#pragma once

#include <array>
#include <cstddef>
#include <type_traits>
#include <utility>

namespace lbdem {

/// D2Q9. Numbering: 0 rest; 1 E, 2 N, 3 W, 4 S (axes); 5 NE, 6 NW, 7 SW, 8 SE (diagonals).
struct D2Q9 {
    static constexpr int D = 2;
    static constexpr int Q = 9;
    static constexpr const char* name = "D2Q9";
    static constexpr std::array<std::array<int, D>, Q> c = {
        {{0, 0}, {1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 1}, {-1, 1}, {-1, -1}, {1, -1}}};
    static constexpr std::array<double, Q> w = {4.0 / 9,  1.0 / 9,  1.0 / 9,  1.0 / 9, 1.0 / 9,
                                                1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36};
    static constexpr std::array<int, Q> opp = {0, 3, 4, 1, 2, 7, 8, 5, 6};
};

/// D3Q19 in the numbering of d'Humieres et al. (2002): 0 rest; 1-6 the axes (+x, -x, +y, -y, +z,
/// -z); 7-10 the xy diagonals, 11-14 the xz diagonals, 15-18 the yz diagonals.
struct D3Q19 {
    static constexpr int D = 3;
    static constexpr int Q = 19;
    static constexpr const char* name = "D3Q19";
    static constexpr std::array<std::array<int, D>, Q> c = {{{0, 0, 0},
                                                             {1, 0, 0},
                                                             {-1, 0, 0},
                                                             {0, 1, 0},
                                                             {0, -1, 0},
                                                             {0, 0, 1},
                                                             {0, 0, -1},
                                                             {1, 1, 0},
                                                             {-1, 1, 0},
                                                             {1, -1, 0},
                                                             {-1, -1, 0},
                                                             {1, 0, 1},
                                                             {-1, 0, 1},
                                                             {1, 0, -1},
                                                             {-1, 0, -1},
                                                             {0, 1, 1},
                                                             {0, -1, 1},
                                                             {0, 1, -1},
                                                             {0, -1, -1}}};
    static constexpr std::array<double, Q> w = {
        1.0 / 3,  1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 36, 1.0 / 36, 1.0 / 36,
        1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36};
    static constexpr std::array<int, Q> opp = {0, 2,  1,  4,  3,  6,  5,  10, 9, 8,
                                               7, 14, 13, 12, 11, 18, 17, 16, 15};
};

inline constexpr double cs2 = 1.0 / 3.0;

/// c_i . u and u . v, each one expression (c_0 u_0 + c_1 u_1 [+ c_2 u_2]) as the 2D code writes them.
template <class L> [[gnu::always_inline]] inline double cdot(int i, const std::array<double, L::D>& u) {
    if constexpr (L::D == 2)
        return L::c[i][0] * u[0] + L::c[i][1] * u[1];
    else
        return L::c[i][0] * u[0] + L::c[i][1] * u[1] + L::c[i][2] * u[2];
}
template <int D>
[[gnu::always_inline]] inline double dot(const std::array<double, D>& u, const std::array<double, D>& v) {
    if constexpr (D == 2)
        return u[0] * v[0] + u[1] * v[1];
    else
        return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

/// How many directions have c_x = +1 (as many have -1): those that cross a face normal to x.
template <class L> constexpr int crossingCount() {
    int n = 0;
    for (int i = 0; i < L::Q; ++i) n += L::c[i][0] == 1;
    return n;
}

/// The directions with c_x = sign (+1 or -1), in the order of the velocity set.
template <class L> constexpr std::array<int, crossingCount<L>()> crossing(int sign) {
    std::array<int, crossingCount<L>()> out{};
    int n = 0;
    for (int i = 0; i < L::Q; ++i)
        if (L::c[i][0] == sign) out[n++] = i;
    return out;
}

/// Directions that cross a face normal to x going right (c_x = +1) and going left (c_x = -1).
template <class L> inline constexpr auto eastwardOf = crossing<L>(+1);
template <class L> inline constexpr auto westwardOf = crossing<L>(-1);

/// The 2D code's names for the D2Q9 descriptor.
namespace d2q9 {
inline constexpr int Q = D2Q9::Q;
constexpr std::array<int, Q> component(int d) {
    std::array<int, Q> a{};
    for (int i = 0; i < Q; ++i) a[i] = D2Q9::c[i][d];
    return a;
}
inline constexpr std::array<int, Q> cx = component(0);
inline constexpr std::array<int, Q> cy = component(1);
inline constexpr const std::array<double, Q>& w = D2Q9::w;
inline constexpr const std::array<int, Q>& opp = D2Q9::opp;
using lbdem::cs2;

inline constexpr std::array<int, 3> eastward = eastwardOf<D2Q9>;
inline constexpr std::array<int, 3> westward = westwardOf<D2Q9>;
static_assert(eastward == std::array<int, 3>{1, 5, 8} && westward == std::array<int, 3>{3, 6, 7});

// equilibrium<D2Q9> is this one: the generic form computes the same values, but inlined into the
// refill and the pressure rule it gave other bits in the JET scenes (FMA contraction across the
// call differs), so D2Q9 keeps the expression of every 2D result (tests/reference).
constexpr double equilibrium(int i, double rho, double ux, double uy) {
    const double cu = cx[i] * ux + cy[i] * uy;
    return w[i] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * (ux * ux + uy * uy));
}
} // namespace d2q9

/// Second-order equilibrium, compressible form, of direction i at density rho and velocity u
/// (for D2Q9 d2q9::equilibrium, its bits).
template <class L>
[[gnu::always_inline]] inline double equilibrium(int i, double rho, const std::array<double, L::D>& u) {
    if constexpr (std::is_same_v<L, D2Q9>) {
        return d2q9::equilibrium(i, rho, u[0], u[1]);
    } else {
        const double cu = cdot<L>(i, u);
        return L::w[i] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * dot<L::D>(u, u));
    }
}

} // namespace lbdem
