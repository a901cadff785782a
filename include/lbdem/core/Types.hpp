// Small value types shared by the modules: Eigen's fixed-size vectors for the 2-vector algebra of
// the DEM pair geometry and the least-squares fits of measured costs and errors.
#pragma once

#include <Eigen/Dense>

#include <vector>

namespace lbdem {

using Vec2 = Eigen::Vector2d;

/// Least-squares line y = a + b x through the points (x[k], y[k]): {a, b}, from the normal
/// equations of the two unknowns (a fixed 2 x 2 system, solved by Eigen's LDLT).
inline Vec2 fitLine(const std::vector<double>& x, const std::vector<double>& y) {
    Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
    Vec2 rhs = Vec2::Zero();
    for (std::size_t k = 0; k < x.size(); ++k) {
        const Vec2 row(1.0, x[k]);
        normal += row * row.transpose();
        rhs += row * y[k];
    }
    return normal.ldlt().solve(rhs);
}

} // namespace lbdem
