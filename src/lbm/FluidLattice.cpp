#include "lbdem/lbm/FluidLattice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lbdem {

namespace {

template <class L> std::array<double, L::D> acceleration(const CollisionParams& p) {
    if constexpr (L::D == 2)
        return {p.gx, p.gy};
    else
        return {p.gx, p.gy, p.gz};
}

} // namespace

template <class L>
FluidLattice<L>::FluidLattice(const BlockFrame& frame, const CollisionParams& collision,
                              const BoundarySpec& boundaries, StoreMode stores)
    : frame_(frame), params_(collision), stores_(stores == StoreMode::Streaming ? stores : StoreMode::Cached),
      kernel_(selectStreamCollide<L>(collision, stores_)), a_(extentOf<L>(frame)), b_(extentOf<L>(frame)),
      src_(&a_), dst_(&b_), links_(boundaries, frame, acceleration<L>(collision)) {}

template <class L> void FluidLattice<L>::initialise(const State& state) {
    const Vec g = acceleration<L>(params_);
    Cell lo{}, hi;
    for (int d = 0; d < D; ++d) hi[d] = frame_.size(d) - 1;
    forBox<D>(lo, hi, [&](const Cell& x) {
        Cell global;
        for (int d = 0; d < D; ++d) global[d] = frame_.origin(d) + x[d];
        double rho = 1.0;
        Vec u{};
        state(global, rho, u);
        // stored populations are post-collision: shift by the forcing so u reads back exactly
        for (int d = 0; d < D; ++d) u[d] = u[d] + 0.5 * g[d];
        const int c = src_->index(x);
        for (int i = 0; i < L::Q; ++i) src_->dir(i)[c] = equilibrium<L>(i, rho, u);
    });
}

template <class L>
void FluidLattice<L>::macroscopic(std::vector<double>& rho, std::array<std::vector<double>, D>& u) const {
    std::size_t cells = 1;
    for (int d = 0; d < D; ++d) cells *= static_cast<std::size_t>(frame_.size(d));
    rho.resize(cells);
    for (auto& v : u) v.resize(cells);
    const Vec g = acceleration<L>(params_);
    const PopulationField<L>& f = *src_;
    Cell lo{}, hi;
    for (int d = 0; d < D; ++d) hi[d] = frame_.size(d) - 1;
    forBox<D>(lo, hi, [&](const Cell& x) {
        double r;
        Vec j;
        f.moments(f.index(x), r, j);
        std::size_t o = 0; // x fastest
        for (int d = D - 1; d >= 0; --d)
            o = o * static_cast<std::size_t>(frame_.size(d)) + static_cast<std::size_t>(x[d]);
        rho[o] = r;
        for (int d = 0; d < D; ++d) u[d][o] = j[d] / r - 0.5 * g[d];
    });
}

template <class L>
void FluidLattice<L>::macroscopic(std::vector<double>& rho, std::vector<double>& ux,
                                  std::vector<double>& uy) const requires(D == 2) {
    std::array<std::vector<double>, 2> u{std::move(ux), std::move(uy)};
    macroscopic(rho, u);
    ux = std::move(u[0]);
    uy = std::move(u[1]);
}

template <class L> void FluidLattice<L>::columnMass(std::vector<double>& mass) const {
    const int n = lineLength();
    mass.assign(static_cast<std::size_t>(frame_.nx), 0.0);
    for (int x = 0; x < frame_.nx; ++x) {
        if (mask_) { // fluid cells only (particles present)
            double s = 0;
            forLines(x, [&](int c0) {
                for (int y = 0; y < n; ++y) {
                    if ((*mask_)[static_cast<std::size_t>(c0 + y)] >= 0) continue;
                    for (int i = 0; i < L::Q; ++i) s += src_->dir(i)[c0 + y];
                }
            });
            mass[static_cast<std::size_t>(x)] = s;
            continue;
        }
        double m = 0;
        for (int i = 0; i < L::Q; ++i) {
            double s = 0;
            forLines(x, [&](int c0) {
                const double* p = src_->dir(i) + c0;
                for (int y = 0; y < n; ++y) s += p[y];
            });
            m += s;
        }
        mass[static_cast<std::size_t>(x)] = m;
    }
}

template <class L> void FluidLattice<L>::continueColumnSums(double* sums, int stride) const {
    const int n = lineLength();
    for (int x = 0; x < frame_.nx; ++x)
        for (int i = 0; i < L::Q; ++i) {
            double s = sums[static_cast<std::size_t>(i) * stride + x];
            forLines(x, [&](int c0) {
                const double* p = src_->dir(i) + c0;
                for (int y = 0; y < n; ++y) s += p[y];
            });
            sums[static_cast<std::size_t>(i) * stride + x] = s;
        }
}

template <class L> void FluidLattice<L>::continueMaskedColumnSums(double* sums) const {
    const int n = lineLength();
    for (int x = 0; x < frame_.nx; ++x) {
        double s = sums[x];
        forLines(x, [&](int c0) {
            for (int y = 0; y < n; ++y) {
                if ((*mask_)[static_cast<std::size_t>(c0 + y)] >= 0) continue;
                for (int i = 0; i < L::Q; ++i) s += src_->dir(i)[c0 + y];
            }
        });
        sums[x] = s;
    }
}

template <class L> double FluidLattice<L>::maxSpeed(Cell& at) const {
    double u2max = 0.0;
    at.fill(0);
    const Vec g = acceleration<L>(params_);
    const PopulationField<L>& f = *src_;
    Cell lo{}, hi;
    for (int d = 0; d < D; ++d) hi[d] = frame_.size(d) - 1;
    bool bad = false;
    forBox<D>(lo, hi, [&](const Cell& x) {
        if (bad) return;
        const int c = f.index(x);
        if (mask_ && (*mask_)[static_cast<std::size_t>(c)] >= 0) return; // inside a particle
        double r;
        Vec j, u;
        f.moments(c, r, j);
        for (int d = 0; d < D; ++d) u[d] = j[d] / r - 0.5 * g[d];
        const double u2 = dot<D>(u, u);
        if (!std::isfinite(u2) || !std::isfinite(r)) {
            at = x;
            bad = true;
            return;
        }
        if (u2 > u2max) {
            u2max = u2;
            at = x;
        }
    });
    return bad ? std::numeric_limits<double>::quiet_NaN() : std::sqrt(u2max);
}

template <class L> bool FluidLattice<L>::allFinite() const {
    const int n = lineLength();
    for (int i = 0; i < L::Q; ++i)
        for (int x = 0; x < frame_.nx; ++x) {
            double s = 0;
            forLines(x, [&](int c0) {
                const double* p = src_->dir(i) + c0;
                for (int y = 0; y < n; ++y) s += p[y] * 0.0; // NaN or inf make s NaN
            });
            if (s != 0.0) return false;
        }
    return true;
}

template class FluidLattice<D2Q9>;
template class FluidLattice<D3Q19>;

} // namespace lbdem
