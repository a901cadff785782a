#include "lbdem/lbm/Boundary.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

namespace lbdem {

using namespace d2q9;

static const char* sideName(Side s) {
    constexpr const char* names[] = {"left", "right", "bottom", "top"};
    return names[static_cast<int>(s)];
}

bool BoundarySpec::periodicX() const {
    return sides[0].size() == 1 && sides[0][0].kind == BoundaryKind::Periodic;
}
bool BoundarySpec::periodicY() const {
    return sides[2].size() == 1 && sides[2][0].kind == BoundaryKind::Periodic;
}

const BoundarySegment& BoundarySpec::segmentAt(Side s, int cell) const {
    for (const auto& seg : sides[static_cast<int>(s)])
        if (cell >= seg.begin && cell < seg.end) return seg;
    throw std::logic_error(std::string("no boundary segment covers cell ") + std::to_string(cell) +
                           " of the " + sideName(s) + " side");
}

std::string BoundarySpec::validate() const {
    for (int s = 0; s < 4; ++s) {
        const int n = s < 2 ? ny : nx;
        int next = 0;
        for (const auto& seg : sides[s]) {
            if (seg.begin != next || seg.end <= seg.begin)
                return std::string("the segments of the ") + sideName(static_cast<Side>(s)) +
                       " side do not tile it (gap or overlap at cell " + std::to_string(next) + ")";
            if (seg.kind == BoundaryKind::Periodic && (seg.begin != 0 || seg.end != n))
                return std::string("periodic must cover the whole ") + sideName(static_cast<Side>(s)) +
                       " side";
            next = seg.end;
        }
        if (next != n)
            return std::string("the segments of the ") + sideName(static_cast<Side>(s)) +
                   " side end at cell " + std::to_string(next) + ", the side has " + std::to_string(n);
    }
    auto isPeriodic = [&](int s) {
        return sides[s].size() == 1 && sides[s][0].kind == BoundaryKind::Periodic;
    };
    auto anyPeriodic = [&](int s) {
        for (const auto& seg : sides[s])
            if (seg.kind == BoundaryKind::Periodic) return true;
        return false;
    };
    if (isPeriodic(0) != isPeriodic(1) || anyPeriodic(0) != isPeriodic(0) || anyPeriodic(1) != isPeriodic(1))
        return "left and right must be periodic together, each as a whole side";
    if (isPeriodic(2) != isPeriodic(3) || anyPeriodic(2) != isPeriodic(2) || anyPeriodic(3) != isPeriodic(3))
        return "bottom and top must be periodic together, each as a whole side";
    return {};
}

BoundaryLinks::BoundaryLinks(const BoundarySpec& spec, const BlockFrame& fr, double gx, double gy)
    : gx_(gx), gy_(gy) {
    const int S = fr.ny + 2;
    auto idx = [&](int x, int y) { return (x + 1) * S + (y + 1); };
    auto inside = [&](int x, int y) { return x >= 0 && x < fr.nx && y >= 0 && y < fr.ny; };
    std::map<const BoundarySegment*, std::size_t> velIndex, presIndex;

    // The rule of segment `seg` on side `side` for the link entering target (tx, ty) along c_i.
    auto apply = [&](const BoundarySegment& seg, Side side, int g, int t, int i, int tx, int ty) {
        const bool vertical = side == Side::Left || side == Side::Right;
        switch (seg.kind) {
        case BoundaryKind::Periodic:
            throw std::logic_error("periodic side reached apply()");
        case BoundaryKind::Wall:
            if (seg.ux == 0.0 && seg.uy == 0.0) {
                wall_.push(g, t, i);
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
                // link midpoint along the side, in cells from the side's origin
                const double along =
                    vertical ? fr.y0 + ty + 0.5 - 0.5 * cy[i] : fr.x0 + tx + 0.5 - 0.5 * cx[i];
                const double s = (along - seg.profileBegin) / (seg.profileEnd - seg.profileBegin);
                factor = 6.0 * s * (1.0 - s); // mean 1, peak 1.5
            }
            vs.links.push(g, t, i);
            vs.delta.push_back(6.0 * w[i] * factor * (cx[i] * seg.ux + cy[i] * seg.uy));
            return;
        }
        case BoundaryKind::Pressure: {
            auto [it, fresh] = presIndex.try_emplace(&seg, pressure_.size());
            if (fresh) {
                pressure_.emplace_back();
                pressure_.back().rho = seg.rho;
                pressure_.back().block = seg.blockBackflow;
                pressure_.back().nx = side == Side::Left ? -1.0 : side == Side::Right ? 1.0 : 0.0;
                pressure_.back().ny = side == Side::Bottom ? -1.0 : side == Side::Top ? 1.0 : 0.0;
            }
            // The node straight inward from the ghost (its normal neighbour), clamped at domain
            // corners, or the link's target where that node faces another segment. On a strip or
            // block edge the normal neighbour of a ghost can be a ghost cell: the halo brings its
            // full populations (first and last rows and columns of the domain), so the link is
            // filled after it.
            int bx = tx - cx[i], by = ty - cy[i];
            bool afterHalo = false;
            if (vertical) {
                bx = bx < 0 ? 0 : fr.nx - 1;
                by = std::clamp(by, -fr.y0, spec.ny - 1 - fr.y0); // the domain's rows
                afterHalo = by < 0 || by >= fr.ny;
            } else {
                by = by < 0 ? 0 : fr.ny - 1;
                const bool ghostColumn = bx < 0 || bx >= fr.nx;
                const bool domainEdge = bx < 0 ? fr.leftIsDomainEdge : fr.rightIsDomainEdge;
                if (ghostColumn && domainEdge) bx = std::clamp(bx, 0, fr.nx - 1);
                afterHalo = ghostColumn && !domainEdge;
            }
            const int along = vertical ? fr.y0 + by : fr.x0 + bx;
            const bool inDomain = vertical || (along >= 0 && along < spec.nx);
            const bool same = inDomain && &spec.segmentAt(side, along) == &seg;
            const int b = same ? idx(bx, by) : t;
            (same && afterHalo ? pressure_[it->second].afterHalo : pressure_[it->second].links).push(g, b, i);
            return;
        }
        }
    };

    for (int gxl = -1; gxl <= fr.nx; ++gxl) {
        for (int gyl = -1; gyl <= fr.ny; ++gyl) {
            if (inside(gxl, gyl)) continue;
            for (int i = 1; i < Q; ++i) {
                const int tx = gxl + cx[i], ty = gyl + cy[i];
                if (!inside(tx, ty)) continue;
                const int g = idx(gxl, gyl), t = idx(tx, ty);
                const bool outX = gxl < 0 || gxl >= fr.nx;
                const bool outY = gyl < 0 || gyl >= fr.ny;
                const Side xSide = gxl < 0 ? Side::Left : Side::Right;
                const Side ySide = gyl < 0 ? Side::Bottom : Side::Top;
                const bool xEdge = gxl < 0 ? fr.leftIsDomainEdge : fr.rightIsDomainEdge;
                const bool yHalo = gyl < 0 ? fr.haloBelow : fr.haloAbove;
                const int wrapY = gyl < 0 ? fr.ny - 1 : 0;
                if (outX && !outY) {
                    if (xEdge) apply(spec.segmentAt(xSide, fr.y0 + ty), xSide, g, t, i, tx, ty);
                    // else: filled by the halo
                } else if (!outX && outY) {
                    if (yHalo) continue; // filled by the halo
                    const BoundarySegment& seg = spec.segmentAt(ySide, fr.x0 + tx);
                    if (seg.kind == BoundaryKind::Periodic)
                        copyLocal_.push(g, idx(gxl, wrapY), i);
                    else
                        apply(seg, ySide, g, t, i, tx, ty);
                } else if (yHalo) { // corner ghost beside a ghost row the halo fills
                    if (xEdge) apply(spec.segmentAt(xSide, fr.y0 + ty), xSide, g, t, i, tx, ty);
                } else { // corner ghost: the link leaves through a corner of the frame on a y side
                    const BoundarySegment& ySeg = spec.segmentAt(ySide, fr.x0 + tx);
                    if (!xEdge) {
                        if (ySeg.kind == BoundaryKind::Periodic)
                            copyAfterHalo_.push(g, idx(gxl, wrapY), i);
                        else
                            apply(ySeg, ySide, g, t, i, tx, ty);
                    } else {
                        const BoundarySegment& xSeg = spec.segmentAt(xSide, fr.y0 + ty);
                        const bool useX = ySeg.kind == BoundaryKind::Periodic ||
                                          xSeg.kind == BoundaryKind::Wall || ySeg.kind != BoundaryKind::Wall;
                        if (useX)
                            apply(xSeg, xSide, g, t, i, tx, ty);
                        else
                            apply(ySeg, ySide, g, t, i, tx, ty);
                    }
                }
            }
        }
    }
}

std::vector<int> BoundaryLinks::wholeCellReads() const {
    std::vector<int> cells;
    for (const auto& p : pressure_) {
        cells.insert(cells.end(), p.links.target.begin(), p.links.target.end());
        cells.insert(cells.end(), p.afterHalo.target.begin(), p.afterHalo.target.end());
    }
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    return cells;
}

void BoundaryLinks::fillLocal(PopulationField<D2Q9>& f, long step) const {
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

void BoundaryLinks::fillPressure(PopulationField<D2Q9>& f, const Links& links,
                                 const PressureSegment& seg) const {
    const double rhoW = seg.rho;
    int last = -1; // the links of one inward node come in a row: its moments once
    double rho = 1.0, ux = 0.0, uy = 0.0;
    for (std::size_t k = 0; k < links.size(); ++k) {
        const int b = links.target[k];
        if (b != last) {
            double jx, jy;
            f.moments(b, rho, jx, jy);
            // post-collision momentum carries the full force; the velocity is half a step behind
            ux = jx / rho - 0.5 * gx_;
            uy = jy / rho - 0.5 * gy_;
            last = b;
        }
        const int d = links.dir[k];
        const double cu = cx[d] * ux + cy[d] * uy;
        const double un = ux * seg.nx + uy * seg.ny;
        if (seg.block && un < 0.0) {
            // backflow blocked: the ghost's equilibrium has b's velocity without its inflow part,
            // at the density extrapolated through the face; b's non-equilibrium part is kept
            const double vx = ux - un * seg.nx, vy = uy - un * seg.ny;
            f.dir(d)[links.ghost[k]] =
                f.dir(d)[b] - equilibrium(d, rho, ux, uy) + equilibrium(d, 2.0 * rhoW - rho, vx, vy);
            continue;
        }
        // ghost = equilibrium at the density extrapolated through the face, rho_g = 2 rho_w - rho_b,
        // plus the non-equilibrium part of the inward node b
        f.dir(d)[links.ghost[k]] =
            f.dir(d)[b] +
            2.0 * w[d] * (rhoW - rho) * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * (ux * ux + uy * uy));
    }
}

void BoundaryLinks::fillAfterHalo(PopulationField<D2Q9>& f) const {
    for (const auto& ps : pressure_) fillPressure(f, ps.afterHalo, ps);
    for (std::size_t k = 0; k < copyAfterHalo_.size(); ++k) {
        const int d = copyAfterHalo_.dir[k];
        f.dir(d)[copyAfterHalo_.ghost[k]] = f.dir(d)[copyAfterHalo_.target[k]];
    }
}

} // namespace lbdem
