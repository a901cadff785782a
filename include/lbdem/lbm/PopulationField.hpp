// PopulationField<L>: the populations of one strip, slab or block of stencil L (Stencil.hpp) as a
// structure of arrays with one ghost layer on every side.
// Local cell (x, y) in 2D, (x, y, z) in 3D, each coordinate in [-1, n_d], lives at index
// sum_d (x_d + 1) * stride(d), the last axis contiguous (stride 1): a 2D column (y) or a 3D line
// along z is contiguous, so the update's inner loop vectorises, and x is the slowest axis, so the
// halo of a strip or slab (a ghost column or plane) is contiguous. Each direction's array starts on
// a 64-byte boundary. For D2Q9 this is the layout of before: (x + 1) * (ny + 2) + (y + 1).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>

#include "lbdem/lbm/Stencil.hpp"

namespace lbdem {

/// The index of local cell x (each coordinate in [-1, n_d]) in a D-dimensional box of n cells with
/// one ghost layer: sum_d (x_d + 1) * stride_d, the last axis contiguous.
template <int D> struct CellIndex {
    std::array<int, D> stride{};
    CellIndex() = default;
    explicit CellIndex(const std::array<int, D>& n) {
        stride[D - 1] = 1;
        for (int d = D - 1; d > 0; --d) stride[d - 1] = stride[d] * (n[d] + 2);
    }
    int operator()(const std::array<int, D>& x) const {
        int c = 0;
        for (int d = 0; d < D; ++d) c += (x[d] + 1) * stride[d];
        return c;
    }
};

/// Calls fn(x) for every x of the box [lo, hi] (inclusive, D-dimensional), x[0] slowest.
template <int D, class Fn> void forBox(const std::array<int, D>& lo, const std::array<int, D>& hi, Fn&& fn) {
    for (int d = 0; d < D; ++d)
        if (hi[d] < lo[d]) return;
    std::array<int, D> x = lo;
    for (;;) {
        fn(static_cast<const std::array<int, D>&>(x));
        int d = D - 1;
        for (; d >= 0; --d) {
            if (++x[d] <= hi[d]) break;
            x[d] = lo[d];
        }
        if (d < 0) return;
    }
}

template <class L> class PopulationField {
public:
    static constexpr int D = L::D;
    static constexpr int Q = L::Q;
    using Extent = std::array<int, D>;

    PopulationField() = default;
    explicit PopulationField(const Extent& n) : n_(n) {
        stride_[D - 1] = 1;
        for (int d = D - 1; d > 0; --d) stride_[d - 1] = stride_[d] * (n_[d] + 2);
        const std::size_t cells = static_cast<std::size_t>(n_[0] + 2) * static_cast<std::size_t>(stride_[0]);
        plane_ = (cells + 7) / 8 * 8; // keep every direction 64-byte aligned
        const std::size_t bytes = plane_ * Q * sizeof(double);
        data_.reset(static_cast<double*>(std::aligned_alloc(64, bytes)));
        if (!data_) throw std::bad_alloc();
        for (std::size_t k = 0; k < plane_ * Q; ++k) data_[k] = 0.0;
    }
    PopulationField(int nx, int ny) requires(D == 2) : PopulationField(Extent{nx, ny}) {}
    PopulationField(int nx, int ny, int nz) requires(D == 3) : PopulationField(Extent{nx, ny, nz}) {}

    const Extent& extent() const { return n_; }
    int n(int d) const { return n_[d]; }
    int nx() const { return n_[0]; }
    int ny() const { return n_[1]; }
    /// Distance between neighbouring cells along axis d (1 on the last axis).
    int stride(int d) const { return stride_[d]; }
    /// Distance between neighbouring x (a 2D column, a 3D plane, with its ghosts).
    int stride() const { return stride_[0]; }
    std::size_t cellsWithGhosts() const { return static_cast<std::size_t>(n_[0] + 2) * stride_[0]; }
    /// Doubles between one direction's array and the next.
    std::size_t plane() const { return plane_; }
    std::size_t bytes() const { return plane_ * Q * sizeof(double); }
    /// Every population zero, ghosts too (as allocated).
    void clear() { std::fill(data_.get(), data_.get() + plane_ * Q, 0.0); }

    int index(const Extent& x) const {
        int c = 0;
        for (int d = 0; d < D; ++d) c += (x[d] + 1) * stride_[d];
        return c;
    }
    int index(int x, int y) const requires(D == 2) { return (x + 1) * stride_[0] + (y + 1); }
    int index(int x, int y, int z) const requires(D == 3) {
        return (x + 1) * stride_[0] + (y + 1) * stride_[1] + (z + 1);
    }
    double* data() { return data_.get(); }
    const double* data() const { return data_.get(); }
    double* dir(int i) { return data_.get() + static_cast<std::size_t>(i) * plane_; }
    const double* dir(int i) const { return data_.get() + static_cast<std::size_t>(i) * plane_; }
    template <class... I> double& at(int i, I... x) { return dir(i)[index(x...)]; }
    template <class... I> double at(int i, I... x) const { return dir(i)[index(x...)]; }

    /// Density and momentum of cell c (its populations summed in direction order).
    void moments(int c, double& rho, std::array<double, D>& j) const {
        rho = 0.0;
        j.fill(0.0);
        for (int i = 0; i < Q; ++i) {
            const double v = dir(i)[c];
            rho += v;
            for (int d = 0; d < D; ++d) j[d] += L::c[i][d] * v;
        }
    }
    void moments(int c, double& rho, double& jx, double& jy) const requires(D == 2) {
        rho = jx = jy = 0.0;
        for (int i = 0; i < Q; ++i) {
            const double v = dir(i)[c];
            rho += v;
            jx += L::c[i][0] * v;
            jy += L::c[i][1] * v;
        }
    }

private:
    struct Free {
        void operator()(double* p) const { std::free(p); }
    };
    Extent n_{};
    Extent stride_{};
    std::size_t plane_ = 0;
    std::unique_ptr<double[], Free> data_;
};

} // namespace lbdem
