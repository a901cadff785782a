// PopulationField: D2Q9 populations of one strip or block as a structure of arrays with one ghost layer.
// Local cell (x, y), x in [-1, nx], y in [-1, ny], lives at index (x + 1) * stride + (y + 1) with
// stride = ny + 2: a column is contiguous, so a strip's halo columns are contiguous and the y loop
// vectorises. Each direction's array starts on a 64-byte boundary.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>

#include "lbdem/lbm/D2Q9.hpp"

namespace lbdem {

class PopulationField {
public:
    PopulationField() = default;
    PopulationField(int nx, int ny) : nx_(nx), ny_(ny), stride_(ny + 2) {
        const std::size_t cells = static_cast<std::size_t>(nx + 2) * static_cast<std::size_t>(stride_);
        plane_ = (cells + 7) / 8 * 8; // keep every direction 64-byte aligned
        const std::size_t bytes = plane_ * d2q9::Q * sizeof(double);
        data_.reset(static_cast<double*>(std::aligned_alloc(64, bytes)));
        if (!data_) throw std::bad_alloc();
        for (std::size_t k = 0; k < plane_ * d2q9::Q; ++k) data_[k] = 0.0;
    }

    int nx() const { return nx_; }
    int ny() const { return ny_; }
    int stride() const { return stride_; }
    std::size_t cellsWithGhosts() const { return static_cast<std::size_t>(nx_ + 2) * stride_; }
    std::size_t bytes() const { return plane_ * d2q9::Q * sizeof(double); }
    /// Every population zero, ghosts too (as allocated).
    void clear() { std::fill(data_.get(), data_.get() + plane_ * d2q9::Q, 0.0); }

    int index(int x, int y) const { return (x + 1) * stride_ + (y + 1); }
    double* dir(int i) { return data_.get() + static_cast<std::size_t>(i) * plane_; }
    const double* dir(int i) const { return data_.get() + static_cast<std::size_t>(i) * plane_; }
    double& at(int i, int x, int y) { return dir(i)[index(x, y)]; }
    double at(int i, int x, int y) const { return dir(i)[index(x, y)]; }

    /// Density and momentum of cell c (its nine populations summed in direction order).
    void moments(int c, double& rho, double& jx, double& jy) const {
        rho = jx = jy = 0.0;
        for (int i = 0; i < d2q9::Q; ++i) {
            const double v = dir(i)[c];
            rho += v;
            jx += d2q9::cx[i] * v;
            jy += d2q9::cy[i] * v;
        }
    }

private:
    struct Free {
        void operator()(double* p) const { std::free(p); }
    };
    int nx_ = 0, ny_ = 0, stride_ = 0;
    std::size_t plane_ = 0;
    std::unique_ptr<double[], Free> data_;
};

} // namespace lbdem
