#include "lbdem/lbm/FluidLattice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lbdem {

using namespace d2q9;

FluidLattice::FluidLattice(const BlockFrame& frame, const CollisionParams& collision,
                           const BoundarySpec& boundaries, StoreMode stores)
    : frame_(frame), params_(collision), stores_(stores == StoreMode::Streaming ? stores : StoreMode::Cached),
      kernel_(selectStreamCollide<D2Q9>(collision, stores_)), a_(frame.nx, frame.ny), b_(frame.nx, frame.ny),
      src_(&a_), dst_(&b_), links_(boundaries, frame, collision.gx, collision.gy) {}

void FluidLattice::initialise(const std::function<void(int, int, double&, double&, double&)>& state) {
    for (int x = 0; x < frame_.nx; ++x)
        for (int y = 0; y < frame_.ny; ++y) {
            double rho = 1.0, ux = 0.0, uy = 0.0;
            state(frame_.x0 + x, frame_.y0 + y, rho, ux, uy);
            // stored populations are post-collision: shift by the forcing so u reads back exactly
            for (int i = 0; i < Q; ++i)
                src_->at(i, x, y) = equilibrium(i, rho, ux + 0.5 * params_.gx, uy + 0.5 * params_.gy);
        }
}

void FluidLattice::macroscopic(std::vector<double>& rho, std::vector<double>& ux,
                               std::vector<double>& uy) const {
    const int nx = frame_.nx, ny = frame_.ny;
    rho.resize(static_cast<std::size_t>(nx) * ny);
    ux.resize(rho.size());
    uy.resize(rho.size());
    const PopulationField<D2Q9>& f = *src_;
    for (int x = 0; x < nx; ++x)
        for (int y = 0; y < ny; ++y) {
            const int c = f.index(x, y);
            double r, jx, jy;
            f.moments(c, r, jx, jy);
            const std::size_t o = static_cast<std::size_t>(y) * nx + x;
            rho[o] = r;
            ux[o] = jx / r - 0.5 * params_.gx;
            uy[o] = jy / r - 0.5 * params_.gy;
        }
}

void FluidLattice::columnMass(std::vector<double>& mass) const {
    mass.assign(static_cast<std::size_t>(frame_.nx), 0.0);
    for (int x = 0; x < frame_.nx; ++x) {
        double m = 0;
        if (mask_) { // fluid cells only (particles present)
            const int c0 = src_->index(x, 0);
            double s = 0;
            for (int y = 0; y < frame_.ny; ++y) {
                if ((*mask_)[static_cast<std::size_t>(c0 + y)] >= 0) continue;
                for (int i = 0; i < Q; ++i) s += src_->dir(i)[c0 + y];
            }
            mass[static_cast<std::size_t>(x)] = s;
            continue;
        }
        for (int i = 0; i < Q; ++i) {
            const double* p = src_->dir(i) + src_->index(x, 0);
            double s = 0;
            for (int y = 0; y < frame_.ny; ++y) s += p[y];
            m += s;
        }
        mass[static_cast<std::size_t>(x)] = m;
    }
}

void FluidLattice::continueColumnSums(double* sums, int stride) const {
    for (int x = 0; x < frame_.nx; ++x)
        for (int i = 0; i < Q; ++i) {
            const double* p = src_->dir(i) + src_->index(x, 0);
            double s = sums[static_cast<std::size_t>(i) * stride + x];
            for (int y = 0; y < frame_.ny; ++y) s += p[y];
            sums[static_cast<std::size_t>(i) * stride + x] = s;
        }
}

void FluidLattice::continueMaskedColumnSums(double* sums) const {
    for (int x = 0; x < frame_.nx; ++x) {
        const int c0 = src_->index(x, 0);
        double s = sums[x];
        for (int y = 0; y < frame_.ny; ++y) {
            if ((*mask_)[static_cast<std::size_t>(c0 + y)] >= 0) continue;
            for (int i = 0; i < Q; ++i) s += src_->dir(i)[c0 + y];
        }
        sums[x] = s;
    }
}

double FluidLattice::maxSpeed(int& xAt, int& yAt) const {
    double u2max = 0.0;
    xAt = yAt = 0;
    const PopulationField<D2Q9>& f = *src_;
    for (int x = 0; x < frame_.nx; ++x) {
        const int c0 = f.index(x, 0);
        for (int y = 0; y < frame_.ny; ++y) {
            const int c = c0 + y;
            if (mask_ && (*mask_)[static_cast<std::size_t>(c)] >= 0) continue; // inside a particle
            double r, jx, jy;
            f.moments(c, r, jx, jy);
            const double ux = jx / r - 0.5 * params_.gx, uy = jy / r - 0.5 * params_.gy;
            const double u2 = ux * ux + uy * uy;
            if (!std::isfinite(u2) || !std::isfinite(r)) {
                xAt = x;
                yAt = y;
                return std::numeric_limits<double>::quiet_NaN();
            }
            if (u2 > u2max) {
                u2max = u2;
                xAt = x;
                yAt = y;
            }
        }
    }
    return std::sqrt(u2max);
}

bool FluidLattice::allFinite() const {
    for (int i = 0; i < Q; ++i)
        for (int x = 0; x < frame_.nx; ++x) {
            const double* p = src_->dir(i) + src_->index(x, 0);
            double s = 0;
            for (int y = 0; y < frame_.ny; ++y) s += p[y] * 0.0; // NaN or inf make s NaN
            if (s != 0.0) return false;
        }
    return true;
}

} // namespace lbdem
