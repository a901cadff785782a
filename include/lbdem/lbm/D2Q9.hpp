// D2Q9 velocity set, weights and opposites (lattice units, c_s^2 = 1/3).
// Numbering: 0 rest; 1 E, 2 N, 3 W, 4 S (axes); 5 NE, 6 NW, 7 SW, 8 SE (diagonals); opp(i) = -c_i.
#pragma once

#include <array>

namespace lbdem::d2q9 {

inline constexpr int Q = 9;
inline constexpr std::array<int, Q> cx = {0, 1, 0, -1, 0, 1, -1, -1, 1};
inline constexpr std::array<int, Q> cy = {0, 0, 1, 0, -1, 1, 1, -1, -1};
inline constexpr std::array<double, Q> w = {4.0 / 9,  1.0 / 9,  1.0 / 9,  1.0 / 9, 1.0 / 9,
                                            1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36};
inline constexpr std::array<int, Q> opp = {0, 3, 4, 1, 2, 7, 8, 5, 6};
inline constexpr double cs2 = 1.0 / 3.0;

/// Directions that cross a vertical strip edge going right (c_x = +1) and going left (c_x = -1).
inline constexpr std::array<int, 3> eastward = {1, 5, 8};
inline constexpr std::array<int, 3> westward = {3, 6, 7};

/// Second-order equilibrium, compressible form.
constexpr double equilibrium(int i, double rho, double ux, double uy) {
    const double cu = cx[i] * ux + cy[i] * uy;
    return w[i] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * (ux * ux + uy * uy));
}

} // namespace lbdem::d2q9
