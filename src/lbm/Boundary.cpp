#include "lbdem/lbm/Boundary.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

namespace lbdem {

const char* sideName(Side s) {
    constexpr const char* names[] = {"left", "right", "bottom", "top", "back", "front"};
    return names[static_cast<int>(s)];
}

bool BoundarySegment::holds(int a, int b, int dimension) const {
    if (dimension == 2) return a >= begin && a < end;
    if (circle) {
        const double da = a + 0.5 - centre[0], db = b + 0.5 - centre[1];
        return da * da + db * db <= radius * radius;
    }
    return a >= begin && a < end && b >= begin2 && b < end2;
}

bool BoundarySpec::periodic(int axis) const {
    if (axis >= dimension) return false;
    const auto& s = sides[static_cast<std::size_t>(2 * axis)];
    return s.size() == 1 && s[0].kind == BoundaryKind::Periodic;
}

const BoundarySegment& BoundarySpec::segmentAt(Side s, int cell, int b) const {
    const auto& segs = sides[static_cast<int>(s)];
    for (auto it = segs.rbegin(); it != segs.rend(); ++it) // the last that holds it: 3D patches
        if (it->holds(cell, b, dimension)) return *it;
    throw std::logic_error(std::string("no boundary segment covers cell ") + std::to_string(cell) +
                           (dimension == 3 ? ", " + std::to_string(b) : std::string()) + " of the " +
                           sideName(s) + " side");
}

std::string BoundarySpec::validate() const {
    for (int s = 0; s < 2 * dimension; ++s) {
        const int axis = s / 2;
        const auto& segs = sides[static_cast<std::size_t>(s)];
        const std::string side = sideName(static_cast<Side>(s));
        if (dimension == 3) {
            // the first segment covers the face, the others are patches on it
            if (segs.empty()) return "the " + side + " face has no boundary";
            const int a = axis == 0 ? 1 : 0, b = axis == 2 ? 1 : 2;
            const BoundarySegment& base = segs[0];
            if (base.circle || base.begin != 0 || base.end != n(a) || base.begin2 != 0 || base.end2 != n(b))
                return "the first segment of the " + side + " face must cover it whole";
            for (std::size_t k = 0; k < segs.size(); ++k)
                if (segs[k].kind == BoundaryKind::Periodic && (k > 0 || segs.size() > 1))
                    return "periodic must cover the whole " + side + " face, with no patch on it";
            continue;
        }
        const int n = s < 2 ? ny : nx;
        int next = 0;
        for (const auto& seg : segs) {
            if (seg.begin != next || seg.end <= seg.begin)
                return std::string("the segments of the ") + side +
                       " side do not tile it (gap or overlap at cell " + std::to_string(next) + ")";
            if (seg.kind == BoundaryKind::Periodic && (seg.begin != 0 || seg.end != n))
                return std::string("periodic must cover the whole ") + side + " side";
            next = seg.end;
        }
        if (next != n)
            return std::string("the segments of the ") + side + " side end at cell " + std::to_string(next) +
                   ", the side has " + std::to_string(n);
    }
    auto isPeriodic = [&](int s) {
        return sides[s].size() == 1 && sides[s][0].kind == BoundaryKind::Periodic;
    };
    auto anyPeriodic = [&](int s) {
        for (const auto& seg : sides[s])
            if (seg.kind == BoundaryKind::Periodic) return true;
        return false;
    };
    constexpr const char* pairs[] = {"left and right", "bottom and top", "back and front"};
    for (int axis = 0; axis < dimension; ++axis) {
        const int lo = 2 * axis, hi = lo + 1;
        if (isPeriodic(lo) != isPeriodic(hi) || anyPeriodic(lo) != isPeriodic(lo) ||
            anyPeriodic(hi) != isPeriodic(hi))
            return std::string(pairs[axis]) + " must be periodic together, each as a whole side";
    }
    return {};
}

namespace {

/// The parabolic profile's factor at the link midpoint `m` (global cells, on the face's axes).
double parabola(const BoundarySegment& seg, const std::array<double, 2>& m, int dimension) {
    auto one = [](double at, int b, int e) {
        const double s = (at - b) / (e - b);
        return 6.0 * s * (1.0 - s); // mean 1, peak 1.5
    };
    if (dimension == 2) return one(m[0], seg.profileBegin, seg.profileEnd);
    if (seg.circle) {
        const double da = m[0] - seg.centre[0], db = m[1] - seg.centre[1];
        return std::max(0.0, 2.0 * (1.0 - (da * da + db * db) / (seg.radius * seg.radius))); // mean 1, peak 2
    }
    return one(m[0], seg.profileBegin, seg.profileEnd) * one(m[1], seg.profileBegin2, seg.profileEnd2);
}

} // namespace

template <class L>
BoundaryLinks<L>::BoundaryLinks(const BoundarySpec& spec, const BlockFrame& fr,
                                const std::array<double, D>& accel)
    : g_(accel) {
    using Cell = std::array<int, D>;
    const Cell n = extentOf<L>(fr);
    const CellIndex<D> idx(n);
    auto inside = [&](const Cell& x) {
        for (int d = 0; d < D; ++d)
            if (x[d] < 0 || x[d] >= n[d]) return false;
        return true;
    };
    // the face's own coordinates (global) of local cell x on the face normal to `axis`
    auto along = [&](int axis, const Cell& x, std::array<int, 2>& out) {
        int k = 0;
        out = {0, 0};
        for (int d = 0; d < D; ++d)
            if (d != axis) out[static_cast<std::size_t>(k++)] = fr.origin(d) + x[d];
    };
    auto segmentOf = [&](Side side, const Cell& x) -> const BoundarySegment& {
        std::array<int, 2> a;
        along(static_cast<int>(side) / 2, x, a);
        return spec.segmentAt(side, a[0], a[1]);
    };
    std::map<const BoundarySegment*, std::size_t> velIndex, presIndex;

    // The rule of segment `seg` on side `side` for the link entering target t along c_i from ghost gc.
    auto apply = [&](const BoundarySegment& seg, Side side, const Cell& gc, const Cell& t, int i) {
        const int axis = static_cast<int>(side) / 2;
        const int gi = idx(gc), ti = idx(t);
        const auto& c = L::c[static_cast<std::size_t>(i)];
        switch (seg.kind) {
        case BoundaryKind::Periodic:
            throw std::logic_error("periodic side reached apply()");
        case BoundaryKind::Wall:
            if (seg.ux == 0.0 && seg.uy == 0.0 && seg.uz == 0.0) {
                wall_.push(gi, ti, i);
                return;
            }
            [[fallthrough]];
        case BoundaryKind::Velocity: {
            auto [it, fresh] = velIndex.try_emplace(&seg, velocity_.size());
            if (fresh) {
                velocity_.emplace_back();
                velocity_.back().rampSteps = seg.kind == BoundaryKind::Velocity ? seg.rampSteps : 0.0;
            }
            VelocitySegment& vs = velocity_[it->second];
            double factor = 1.0;
            if (seg.kind == BoundaryKind::Velocity && seg.profile == Profile::Parabolic) {
                // link midpoint on the face, in cells from the face's origin
                std::array<double, 2> m{};
                int k = 0;
                for (int d = 0; d < D; ++d)
                    if (d != axis) m[static_cast<std::size_t>(k++)] = fr.origin(d) + t[d] + 0.5 - 0.5 * c[d];
                factor = parabola(seg, m, D);
            }
            vs.links.push(gi, ti, i);
            if constexpr (D == 2)
                vs.delta.push_back(6.0 * L::w[i] * factor * (c[0] * seg.ux + c[1] * seg.uy));
            else
                vs.delta.push_back(6.0 * L::w[i] * factor * (c[0] * seg.ux + c[1] * seg.uy + c[2] * seg.uz));
            return;
        }
        case BoundaryKind::Pressure: {
            auto [it, fresh] = presIndex.try_emplace(&seg, pressure_.size());
            if (fresh) {
                pressure_.emplace_back();
                pressure_.back().rho = seg.rho;
                pressure_.back().block = seg.blockBackflow;
                pressure_.back().normal[static_cast<std::size_t>(axis)] =
                    static_cast<int>(side) % 2 ? 1.0 : -1.0;
            }
            // The node straight inward from the ghost (its normal neighbour), clamped at domain
            // edges and corners, or the link's target where that node faces another segment. On a
            // block edge the normal neighbour of a ghost can be a ghost cell: the halo brings its
            // full populations (the domain's outermost cells), so the link is filled after it.
            // Along x (the axis strips and slabs cut) a ghost column is clamped only at a domain
            // edge; along y and z the node is clamped to the domain's cells.
            Cell b = gc;
            b[axis] = static_cast<int>(side) % 2 ? n[axis] - 1 : 0;
            bool afterHalo = false, inDomain = true;
            for (int d = 0; d < D; ++d) {
                if (d == axis) continue;
                if (d == 0) {
                    const bool ghost = b[0] < 0 || b[0] >= n[0];
                    const bool domainEdge = !fr.halo(0, b[0] < 0 ? 0 : 1);
                    if (ghost && domainEdge) b[0] = std::clamp(b[0], 0, n[0] - 1);
                    afterHalo = afterHalo || (ghost && !domainEdge);
                    const int X = fr.x0 + b[0];
                    inDomain = inDomain && X >= 0 && X < spec.nx;
                } else {
                    b[d] =
                        std::clamp(b[d], -fr.origin(d), spec.n(d) - 1 - fr.origin(d)); // the domain's cells
                    afterHalo = afterHalo || b[d] < 0 || b[d] >= n[d];
                }
            }
            const bool same = inDomain && &segmentOf(side, b) == &seg;
            const int bi = same ? idx(b) : ti;
            (same && afterHalo ? pressure_[it->second].afterHalo : pressure_[it->second].links)
                .push(gi, bi, i);
            return;
        }
        }
    };

    Cell lo, hi;
    for (int d = 0; d < D; ++d) lo[d] = -1, hi[d] = n[d];
    forBox<D>(lo, hi, [&](const Cell& gc) {
        if (inside(gc)) return;
        for (int i = 1; i < L::Q; ++i) {
            Cell t;
            for (int d = 0; d < D; ++d)
                t[d] = gc[d] + L::c[static_cast<std::size_t>(i)][static_cast<std::size_t>(d)];
            if (!inside(t)) continue;
            // the faces the link leaves through: the halo fills those it may (neighbours, the
            // periodic image between blocks); the frame's own rules the others
            bool any = false, haloToo = false, real = false;
            Cell wrapped = gc;
            for (int d = 0; d < D; ++d) {
                if (gc[d] >= 0 && gc[d] < n[d]) continue;
                const int high = gc[d] >= n[d] ? 1 : 0;
                if (fr.halo(d, high)) {
                    haloToo = true;
                    continue;
                }
                any = true;
                if (spec.periodic(d))
                    wrapped[d] = high ? 0 : n[d] - 1; // a periodic axis the frame spans whole
                else
                    real = true;
            }
            if (!any) continue; // filled by the halo
            const int g = idx(gc);
            if (!real) { // only periodic faces: a copy of the image, after the halo if it is a ghost
                (haloToo ? copyAfterHalo_ : copyLocal_).push(g, idx(wrapped), i);
                continue;
            }
            // the first boundary face (x, y, z) that is a wall there, else the first
            int chosen = -1;
            for (int d = 0; d < D; ++d) {
                if (gc[d] >= 0 && gc[d] < n[d]) continue;
                const int high = gc[d] >= n[d] ? 1 : 0;
                if (fr.halo(d, high) || spec.periodic(d)) continue;
                const Side side = static_cast<Side>(2 * d + high);
                if (chosen < 0) chosen = 2 * d + high;
                if (segmentOf(side, t).kind == BoundaryKind::Wall) {
                    chosen = 2 * d + high;
                    break;
                }
            }
            const Side side = static_cast<Side>(chosen);
            apply(segmentOf(side, t), side, gc, t, i);
        }
    });
}

template <class L> std::vector<int> BoundaryLinks<L>::wholeCellReads() const {
    std::vector<int> cells;
    for (const auto& p : pressure_) {
        cells.insert(cells.end(), p.links.target.begin(), p.links.target.end());
        cells.insert(cells.end(), p.afterHalo.target.begin(), p.afterHalo.target.end());
    }
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    return cells;
}

template <class L> void BoundaryLinks<L>::fillLocal(PopulationField<L>& f, long step) const {
    constexpr auto& opp = L::opp;
    for (std::size_t k = 0; k < wall_.size(); ++k) {
        const int d = wall_.dir[k];
        f.dir(d)[wall_.ghost[k]] = f.dir(opp[d])[wall_.target[k]];
    }
    for (const auto& vs : velocity_) {
        double scale = 1.0;
        if (vs.rampSteps > 0.0 && static_cast<double>(step) < vs.rampSteps)
            scale = 0.5 * (1.0 - std::cos(std::numbers::pi * static_cast<double>(step) / vs.rampSteps));
        for (std::size_t k = 0; k < vs.links.size(); ++k) {
            const int d = vs.links.dir[k];
            f.dir(d)[vs.links.ghost[k]] = f.dir(opp[d])[vs.links.target[k]] + scale * vs.delta[k];
        }
    }
    for (const auto& ps : pressure_) fillPressure(f, ps.links, ps);
    for (std::size_t k = 0; k < copyLocal_.size(); ++k) {
        const int d = copyLocal_.dir[k];
        f.dir(d)[copyLocal_.ghost[k]] = f.dir(d)[copyLocal_.target[k]];
    }
}

template <class L>
void BoundaryLinks<L>::fillPressure(PopulationField<L>& f, const Links& links,
                                    const PressureSegment& seg) const {
    const double rhoW = seg.rho;
    int last = -1; // the links of one inward node come in a row: its moments once
    // 2D: the arithmetic as it always was. The one loop below for both gave other bits in the JET
    // scenes (tried: the same expressions, contracted otherwise once written over arrays), so 2D keeps it.
    if constexpr (D == 2) {
        const double nx = seg.normal[0], ny = seg.normal[1];
        double rho = 1.0, ux = 0.0, uy = 0.0;
        for (std::size_t k = 0; k < links.size(); ++k) {
            const int b = links.target[k];
            if (b != last) {
                double jx, jy;
                f.moments(b, rho, jx, jy);
                // post-collision momentum carries the full force; the velocity is half a step behind
                ux = jx / rho - 0.5 * g_[0];
                uy = jy / rho - 0.5 * g_[1];
                last = b;
            }
            const int d = links.dir[k];
            const double cu = d2q9::cx[d] * ux + d2q9::cy[d] * uy;
            const double un = ux * nx + uy * ny;
            if (seg.block && un < 0.0) {
                // backflow blocked: the ghost's equilibrium has b's velocity without its inflow part,
                // at the density extrapolated through the face; b's non-equilibrium part is kept
                const double vx = ux - un * nx, vy = uy - un * ny;
                f.dir(d)[links.ghost[k]] = f.dir(d)[b] - d2q9::equilibrium(d, rho, ux, uy) +
                                           d2q9::equilibrium(d, 2.0 * rhoW - rho, vx, vy);
                continue;
            }
            // ghost = equilibrium at the density extrapolated through the face, rho_g = 2 rho_w - rho_b,
            // plus the non-equilibrium part of the inward node b
            f.dir(d)[links.ghost[k]] =
                f.dir(d)[b] + 2.0 * d2q9::w[d] * (rhoW - rho) *
                                  (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * (ux * ux + uy * uy));
        }
    } else {
        double rho = 1.0;
        std::array<double, D> u{};
        for (std::size_t k = 0; k < links.size(); ++k) {
            const int b = links.target[k];
            if (b != last) {
                std::array<double, D> j;
                f.moments(b, rho, j);
                for (int e = 0; e < D; ++e) u[e] = j[e] / rho - 0.5 * g_[e];
                last = b;
            }
            const int d = links.dir[k];
            const double un = dot<D>(u, seg.normal);
            if (seg.block && un < 0.0) {
                std::array<double, D> v;
                for (int e = 0; e < D; ++e) v[e] = u[e] - un * seg.normal[e];
                f.dir(d)[links.ghost[k]] =
                    f.dir(d)[b] - equilibrium<L>(d, rho, u) + equilibrium<L>(d, 2.0 * rhoW - rho, v);
                continue;
            }
            const double cu = cdot<L>(d, u);
            f.dir(d)[links.ghost[k]] =
                f.dir(d)[b] +
                2.0 * L::w[d] * (rhoW - rho) * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * dot<D>(u, u));
        }
    }
}

template <class L> void BoundaryLinks<L>::fillAfterHalo(PopulationField<L>& f) const {
    for (const auto& ps : pressure_) fillPressure(f, ps.afterHalo, ps);
    for (std::size_t k = 0; k < copyAfterHalo_.size(); ++k) {
        const int d = copyAfterHalo_.dir[k];
        f.dir(d)[copyAfterHalo_.ghost[k]] = f.dir(d)[copyAfterHalo_.target[k]];
    }
}

template class BoundaryLinks<D2Q9>;
template class BoundaryLinks<D3Q19>;

} // namespace lbdem
