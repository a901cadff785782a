#include "lbdem/coupling/SolidCoupling.hpp"

#include <algorithm>
#include <cmath>

#include "lbdem/lbm/D2Q9.hpp"

namespace lbdem::coupling {

using namespace d2q9;

namespace {
double density(const PopulationField& f, int c) {
    double r = 0.0;
    for (int i = 0; i < Q; ++i) r += f.dir(i)[c];
    return r;
}
}  // namespace

SolidCoupling::SolidCoupling(const StripFrame& frame, double hydraulicRatio, double dx, double dt)
    : frame_(frame), ratio_(hydraulicRatio), dx_(dx), dt_(dt), stride_(frame.ny + 2) {
    const std::size_t cells = static_cast<std::size_t>(frame.nx + 2) * static_cast<std::size_t>(stride_);
    solid_.assign(cells, -1);
    wasSolid_.assign(cells, 0);
    stats_.coveredMass.assign(static_cast<std::size_t>(frame.nx), 0.0);
    stats_.refilledMass.assign(static_cast<std::size_t>(frame.nx), 0.0);
}

void SolidCoupling::addLink(int disc, int cell, int gx, int gy, int i, double q) {
    if (forces_.empty() || partialDisc_.back() != disc || forces_.back().column != gx) {
        forces_.push_back({discs_[static_cast<std::size_t>(disc)].id, gx, 0.0, 0.0, 0.0});
        partialDisc_.push_back(disc);
    }
    const int nx = frame_.nx, ny = frame_.ny, lx = gx - frame_.x0;
    Link l;
    l.cell = cell;
    l.partial = static_cast<int>(forces_.size()) - 1;
    l.gx = gx;
    l.gy = gy;
    l.i = static_cast<std::uint8_t>(i);
    l.q = q;
    const int sx2 = lx - cx[i], sy2 = gy - cy[i];
    const int c2 = cell - cx[i] * stride_ - cy[i];
    l.second = (sx2 >= -1 && sx2 <= nx && sy2 >= 0 && sy2 < ny && solid_[static_cast<std::size_t>(c2)] < 0) ? c2 : -1;
    const bool early = lx >= kEdgeWidth && lx < nx - kEdgeWidth;
    (early ? earlyLinks_ : lateLinks_).push_back(l);
}

void SolidCoupling::remap(const dem::ParticleStore& p, const PopulationField& f) {
    const int nx = frame_.nx, ny = frame_.ny, x0 = frame_.x0;
    // forget the flags of two steps ago, remember the last map as "was solid"
    for (const SolidCell& s : previous_) wasSolid_[static_cast<std::size_t>(s.cell)] = 0;
    for (const SolidCell& s : solidCells_) {
        solid_[static_cast<std::size_t>(s.cell)] = -1;
        wasSolid_[static_cast<std::size_t>(s.cell)] = 1;
    }
    previous_.swap(solidCells_);
    solidCells_.clear();

    // the discs in global lattice coordinates (cell centres at integers) and lattice units; the
    // last map's discs give the wall velocity of the cells they uncover
    previousDiscs_.swap(discs_);
    discs_.resize(static_cast<std::size_t>(p.size()));
    const double toLattice = dt_ / dx_;
    for (int k = 0; k < p.size(); ++k) {
        Disc& d = discs_[static_cast<std::size_t>(k)];
        d.x = p.x[k] / dx_ - 0.5;
        d.y = p.y[k] / dx_ - 0.5;
        d.r = ratio_ * p.r[k] / dx_;
        d.ux = p.vx[k] * toLattice;
        d.uy = p.vy[k] * toLattice;
        d.w = p.w[k] * dt_;
        d.id = p.id[k];
    }
    // fixed rings (solid outside a circle) as pseudo discs after the particles, ids -1, -2, ...
    const int nDiscs = p.size();
    for (std::size_t g = 0; g < rings_.size(); ++g) {
        Disc d{rings_[g][0] / dx_ - 0.5, rings_[g][1] / dx_ - 0.5, rings_[g][2] / dx_, 0.0, 0.0, 0.0,
               -1 - static_cast<std::int64_t>(g)};
        discs_.push_back(d);
    }
    // mark covered cells (columns [-1, nx], rows [0, ny)); a cell in two circles goes to the lower id.
    // Per column the covered rows are an interval (the chord), found from sqrt and then settled by
    // the exact test |x - X|^2 < R^2 at its ends; the intervals are kept for the link search.
    spans_.resize(static_cast<std::size_t>(p.size()));
    for (int k = 0; k < p.size(); ++k) {
        const Disc& d = discs_[static_cast<std::size_t>(k)];
        Span& sp = spans_[static_cast<std::size_t>(k)];
        sp.x0 = static_cast<int>(std::floor(d.x - d.r)) - 1;
        const int x1 = static_cast<int>(std::ceil(d.x + d.r)) + 1;
        sp.lo.assign(static_cast<std::size_t>(x1 - sp.x0 + 1), 1);
        sp.hi.assign(sp.lo.size(), 0);  // empty: lo > hi
        auto inside = [&](int gx, int gy) {
            const double ex = gx - d.x, ey = gy - d.y;
            return ex * ex + ey * ey < d.r * d.r;
        };
        for (int gx = sp.x0; gx <= x1; ++gx) {
            const double ex = gx - d.x, h2 = d.r * d.r - ex * ex;
            if (h2 <= 0.0) continue;
            const double h = std::sqrt(h2);
            int ya = static_cast<int>(std::ceil(d.y - h)), yb = static_cast<int>(std::floor(d.y + h));
            while (ya <= yb && !inside(gx, ya)) ++ya;
            while (inside(gx, ya - 1)) --ya;
            while (yb >= ya && !inside(gx, yb)) --yb;
            while (inside(gx, yb + 1)) ++yb;
            ya = std::max(ya, 0);
            yb = std::min(yb, ny - 1);
            sp.lo[static_cast<std::size_t>(gx - sp.x0)] = ya;
            sp.hi[static_cast<std::size_t>(gx - sp.x0)] = yb;
            if (gx < x0 - 1 || gx > x0 + nx) continue;
            const int base = (gx - x0 + 1) * stride_ + 1;
            for (int gy = ya; gy <= yb; ++gy) {
                const int c = base + gy;
                int& owner = solid_[static_cast<std::size_t>(c)];
                if (owner < 0) {
                    owner = k;
                    solidCells_.push_back({c, gx - x0, gy, k});
                } else if (d.id < discs_[static_cast<std::size_t>(owner)].id) {
                    owner = k;
                }
            }
        }
    }
    // rings: every cell of the strip outside the circle is wall (they never move: no refill)
    for (std::size_t g = 0; g < rings_.size(); ++g) {
        const int k = nDiscs + static_cast<int>(g);
        const Disc& d = discs_[static_cast<std::size_t>(k)];
        for (int gx = x0 - 1; gx <= x0 + nx; ++gx)
            for (int gy = 0; gy < ny; ++gy) {
                const double ex = gx - d.x, ey = gy - d.y;
                if (ex * ex + ey * ey < d.r * d.r) continue;
                const int c = (gx - x0 + 1) * stride_ + gy + 1;
                if (solid_[static_cast<std::size_t>(c)] >= 0) continue;
                solid_[static_cast<std::size_t>(c)] = k;
                solidCells_.push_back({c, gx - x0, gy, k});
            }
    }
    // owners (a lower id may have taken a cell over) and the newly covered cells
    for (SolidCell& sc : solidCells_) {
        sc.owner = solid_[static_cast<std::size_t>(sc.cell)];
        if (!wasSolid_[static_cast<std::size_t>(sc.cell)] && sc.lx >= 0 && sc.lx < nx) newlyCovered_.push_back(sc.cell);
    }
    // mass of the newly covered cells, added in cell order (columns, then rows): rank-count invariant
    std::sort(newlyCovered_.begin(), newlyCovered_.end());
    for (int c : newlyCovered_) {
        ++stats_.covered;
        stats_.coveredMass[static_cast<std::size_t>(c / stride_ - 1)] += density(f, c);  // few cells
    }
    newlyCovered_.clear();
    stats_.solidCells = static_cast<long>(solidCells_.size());
    // cells uncovered since the last map: refilled before the interior update, or after the halo
    // when their neighbours include ghost cells
    earlyRefill_.clear();
    lateRefill_.clear();
    for (int s = 0; s < 2; ++s) {
        edgeRefill_[s].clear();
        ghostRefill_[s].clear();
    }
    for (const SolidCell& s : previous_) {
        if (solid_[static_cast<std::size_t>(s.cell)] >= 0) continue;
        const int lx = s.lx, gy = s.y;
        if (lx == -1) ghostRefill_[0].push_back(gy);
        else if (lx == nx) ghostRefill_[1].push_back(gy);
        else if (lx == 0 || lx == nx - 1) lateRefill_.push_back(s);
        else earlyRefill_.push_back(s);
        if (lx == 0) edgeRefill_[0].push_back(gy);
        if (lx == nx - 1) edgeRefill_[1].push_back(gy);
    }
    auto byCell = [](const SolidCell& u, const SolidCell& v) { return u.cell < v.cell; };
    std::sort(earlyRefill_.begin(), earlyRefill_.end(), byCell);  // cell order: the mass sums
    std::sort(lateRefill_.begin(), lateRefill_.end(), byCell);
    for (int s = 0; s < 2; ++s) {
        std::sort(edgeRefill_[s].begin(), edgeRefill_[s].end());
        std::sort(ghostRefill_[s].begin(), ghostRefill_[s].end());
    }
    // links from this strip's fluid cells into the circles, disc by disc, columns then rows then
    // directions: the order of the force sums
    earlyLinks_.clear();
    lateLinks_.clear();
    forces_.clear();
    partialDisc_.clear();
    for (int k = 0; k < p.size(); ++k) {
        const Disc& d = discs_[static_cast<std::size_t>(k)];
        const Span& sp = spans_[static_cast<std::size_t>(k)];
        const int ncol = static_cast<int>(sp.lo.size());
        auto lo = [&](int j) { return j >= 0 && j < ncol ? sp.lo[static_cast<std::size_t>(j)] : 1; };
        auto hi = [&](int j) { return j >= 0 && j < ncol ? sp.hi[static_cast<std::size_t>(j)] : 0; };
        for (int j = 0; j < ncol; ++j) {
            const int gx = sp.x0 + j;
            if (gx < x0 || gx >= x0 + nx) continue;  // links start from this strip's cells
            // fluid cells next to the circle: within one row of the chords of this and the
            // neighbouring columns, outside this column's chord
            int ylo = ny, yhi = -1;
            for (int jj = j - 1; jj <= j + 1; ++jj)
                if (lo(jj) <= hi(jj)) {
                    ylo = std::min(ylo, lo(jj) - 1);
                    yhi = std::max(yhi, hi(jj) + 1);
                }
            ylo = std::max(ylo, 0);
            yhi = std::min(yhi, ny - 1);
            const int lx = gx - x0;
            for (int gy = ylo; gy <= yhi; ++gy) {
                if (gy >= lo(j) && gy <= hi(j)) {
                    gy = hi(j);
                    continue;
                }
                const int c = (lx + 1) * stride_ + gy + 1;
                if (solid_[static_cast<std::size_t>(c)] >= 0) continue;
                for (int i = 1; i < Q; ++i) {
                    const int sy = gy + cy[i];
                    if (sy < 0 || sy >= ny) continue;
                    const int cs = c + cx[i] * stride_ + cy[i];
                    if (solid_[static_cast<std::size_t>(cs)] != k) continue;
                    // first crossing of the ray x_f + t c_i with the circle, t in (0, 1]
                    const double px = gx - d.x, py = gy - d.y;
                    const double a = cx[i] * cx[i] + cy[i] * cy[i];
                    const double b = 2.0 * (cx[i] * px + cy[i] * py);
                    const double cc = px * px + py * py - d.r * d.r;
                    const double disc = std::max(0.0, b * b - 4.0 * a * cc);
                    const double q = std::clamp((-b - std::sqrt(disc)) / (2.0 * a), 1e-6, 1.0);
                    addLink(k, c, gx, gy, i, q);
                }
            }
        }
    }
    // links from fluid cells inside a ring to its wall: the ray leaves the circle (larger root)
    for (std::size_t g = 0; g < rings_.size(); ++g) {
        const int k = nDiscs + static_cast<int>(g);
        const Disc& d = discs_[static_cast<std::size_t>(k)];
        for (int gx = x0; gx < x0 + nx; ++gx) {
            const int lx = gx - x0;
            for (int gy = 0; gy < ny; ++gy) {
                const double px = gx - d.x, py = gy - d.y;
                const double r2 = px * px + py * py;
                if (r2 >= d.r * d.r || r2 < (d.r - 2.0) * (d.r - 2.0)) continue;
                const int c = (lx + 1) * stride_ + gy + 1;
                if (solid_[static_cast<std::size_t>(c)] >= 0) continue;
                for (int i = 1; i < Q; ++i) {
                    const int sy = gy + cy[i];
                    if (sy < 0 || sy >= ny) continue;
                    const int cs = c + cx[i] * stride_ + cy[i];
                    if (solid_[static_cast<std::size_t>(cs)] != k) continue;
                    const double a = cx[i] * cx[i] + cy[i] * cy[i];
                    const double b = 2.0 * (cx[i] * px + cy[i] * py);
                    const double cc = r2 - d.r * d.r;
                    const double q = std::clamp((-b + std::sqrt(std::max(0.0, b * b - 4.0 * a * cc))) / (2.0 * a), 1e-6, 1.0);
                    addLink(k, c, gx, gy, i, q);
                }
            }
        }
    }
    stats_.links = static_cast<long>(earlyLinks_.size() + lateLinks_.size());
    // stable counting sort of the early links by column: a (particle, column) keeps its order
    columnStart_.assign(static_cast<std::size_t>(nx) + 1, 0);
    for (const Link& l : earlyLinks_) ++columnStart_[static_cast<std::size_t>(l.gx - x0) + 1];
    for (int x = 0; x < nx; ++x) columnStart_[static_cast<std::size_t>(x) + 1] += columnStart_[static_cast<std::size_t>(x)];
    earlyByColumn_.resize(earlyLinks_.size());
    {
        std::vector<int>& fill = fillScratch_;
        fill.assign(columnStart_.begin(), columnStart_.end() - 1);
        for (const Link& l : earlyLinks_) earlyByColumn_[static_cast<std::size_t>(fill[static_cast<std::size_t>(l.gx - x0)]++)] = l;
    }
}

void SolidCoupling::refill(PopulationField& f, const std::vector<SolidCell>& cells) {
    for (const SolidCell& s : cells) {
        double rho = 0.0;
        int n = 0;
        const int lx = s.lx, gy = s.y;
        const Disc& d = previousDiscs_[static_cast<std::size_t>(s.owner)];  // it covered the cell
        const double ux = d.ux - d.w * (gy - d.y), uy = d.uy + d.w * (frame_.x0 + lx - d.x);
        for (int i = 1; i < Q; ++i) {
            const int nbx = lx + cx[i], nby = gy + cy[i];
            if (nbx < -1 || nbx > frame_.nx || nby < 0 || nby >= frame_.ny) continue;
            const int nb = s.cell + cx[i] * stride_ + cy[i];
            if (solid_[static_cast<std::size_t>(nb)] >= 0 || wasSolid_[static_cast<std::size_t>(nb)]) continue;
            rho += density(f, nb);
            ++n;
        }
        rho = n > 0 ? rho / n : 1.0;
        for (int i = 0; i < Q; ++i) f.dir(i)[s.cell] = equilibrium(i, rho, ux, uy);
        ++stats_.refilled;
        stats_.refilledMass[static_cast<std::size_t>(lx)] += rho;
    }
}

void SolidCoupling::fillLinks(PopulationField& f, std::vector<Link>::const_iterator begin,
                              std::vector<Link>::const_iterator end) {
    const int stride = stride_;
    for (auto it = begin; it != end; ++it) {
        const Link& l = *it;
        const int i = l.i, o = opp[i];
        const Disc& d = discs_[static_cast<std::size_t>(partialDisc_[static_cast<std::size_t>(l.partial)])];
        // wall point relative to the centre, and the wall velocity there
        const double rx = l.gx - d.x + l.q * cx[i], ry = l.gy - d.y + l.q * cy[i];
        const double uwx = d.ux - d.w * ry, uwy = d.uy + d.w * rx;
        const double fi = f.dir(i)[l.cell];
        const double cu = -6.0 * w[i] * (cx[i] * uwx + cy[i] * uwy);  // 2 w rho0 (c_o . u_w) / c_s^2
        double v;
        if (l.q >= 0.5) v = (fi + (2.0 * l.q - 1.0) * f.dir(o)[l.cell] + cu) / (2.0 * l.q);
        else if (l.second >= 0) v = 2.0 * l.q * fi + (1.0 - 2.0 * l.q) * f.dir(i)[l.second] + cu;
        else v = fi + cu;  // no second fluid node (thin gap, touching discs): half-way bounce-back
        f.dir(o)[l.cell + cx[i] * stride + cy[i]] = v;
        // Wen et al. (2014): F = (c_i - u_w) f_i^out - (c_o - u_w) f_o^in, with c_o = -c_i
        const double fx = (cx[i] - uwx) * fi + (cx[i] + uwx) * v;
        const double fy = (cy[i] - uwy) * fi + (cy[i] + uwy) * v;
        ColumnForce& out = forces_[static_cast<std::size_t>(l.partial)];
        out.fx += fx;
        out.fy += fy;
        out.t += rx * fy - ry * fx;
    }
}

void SolidCoupling::applyEarlyRefills(PopulationField& f) { refill(f, earlyRefill_); }

void SolidCoupling::fillEarlyColumns(PopulationField& f, int x0, int x1) {
    x0 = std::max(x0, 0);
    x1 = std::min(x1, frame_.nx);
    if (x0 >= x1) return;
    fillLinks(f, earlyByColumn_.begin() + columnStart_[static_cast<std::size_t>(x0)],
              earlyByColumn_.begin() + columnStart_[static_cast<std::size_t>(x1)]);
}

void SolidCoupling::applyLateRefills(PopulationField& f) { refill(f, lateRefill_); }

void SolidCoupling::applyLateLinks(PopulationField& f) { fillLinks(f, lateLinks_.begin(), lateLinks_.end()); }

void SolidCoupling::paintSolid(std::vector<double>& rho, std::vector<double>& ux, std::vector<double>& uy) const {
    for (const SolidCell& s : solidCells_) {
        if (s.lx < 0 || s.lx >= frame_.nx) continue;
        const Disc& d = discs_[static_cast<std::size_t>(s.owner)];
        const std::size_t k = static_cast<std::size_t>(s.y) * frame_.nx + s.lx;
        rho[k] = 1.0;
        ux[k] = d.ux - d.w * (s.y - d.y);
        uy[k] = d.uy + d.w * (frame_.x0 + s.lx - d.x);
    }
}

void SolidCoupling::settleSolid(PopulationField& f) const {
    for (const SolidCell& s : solidCells_) {
        const Disc& d = discs_[static_cast<std::size_t>(s.owner)];
        const double ux = d.ux - d.w * (s.y - d.y), uy = d.uy + d.w * (frame_.x0 + s.lx - d.x);
        for (int i = 0; i < Q; ++i) f.dir(i)[s.cell] = equilibrium(i, 1.0, ux, uy);
    }
}

}  // namespace lbdem::coupling
