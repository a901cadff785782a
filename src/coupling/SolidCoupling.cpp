#include "lbdem/coupling/SolidCoupling.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "lbdem/lbm/Stencil.hpp"

namespace lbdem::coupling {

using namespace d2q9;

namespace {
double density(const PopulationField<D2Q9>& f, int c) {
    double r = 0.0;
    for (int i = 0; i < Q; ++i) r += f.dir(i)[c];
    return r;
}
} // namespace

SolidCoupling::SolidCoupling(const BlockFrame& frame, double hydraulicRatio, const UnitConverter& units,
                             double remapTolerance, int domainRows, double margin)
    : frame_(frame), ratio_(hydraulicRatio), units_(units), tolerance_(remapTolerance), stride_(frame.ny + 2),
      rows_(domainRows < 0 ? frame.ny : domainRows), margin_(margin), rowLo_(std::max(-1, -frame.y0)),
      rowHi_(std::min(frame.ny, rows_ - 1 - frame.y0)) {
    const std::size_t cells = static_cast<std::size_t>(frame.nx + 2) * static_cast<std::size_t>(stride_);
    const std::size_t columns = static_cast<std::size_t>(frame.nx) + 2;
    solid_.assign(cells, -1);
    wasSolid_.assign(cells, 0);
    dirty_.assign(columns, 0);
    dirtyRows_.resize(columns);
    previousRows_.resize(columns);
    links_.resize(static_cast<std::size_t>(frame.nx));
    partials_.resize(static_cast<std::size_t>(frame.nx));
    partialOffset_.assign(static_cast<std::size_t>(frame.nx) + 1, 0);
    oldColumn_.assign(static_cast<std::size_t>(frame.ny) + 2, -1);
    movedPerColumn_.assign(static_cast<std::size_t>(frame.nx), 0.0);
    columnSplit_.assign(static_cast<std::size_t>(frame.nx), 0);
    ahead_.assign(static_cast<std::size_t>(frame.nx), 0);
    done_.assign(static_cast<std::size_t>(frame.nx), 0);
    const std::size_t owned = static_cast<std::size_t>(frame.nx) * static_cast<std::size_t>(frame.ny);
    stats_.coveredMass.assign(owned, 0.0);
    stats_.refilledMass.assign(owned, 0.0);
}

void SolidCoupling::addLink(std::vector<Link>& out, int disc, int cell, int lx, int gy, int i, double q) {
    const int nx = frame_.nx;
    Link l;
    l.q = q;
    l.cell = cell;
    l.partial = 0; // set once the column's discs are known (linkColumn)
    l.i = static_cast<std::uint8_t>(i);
    auto blocked = [&](int dx, int dy) { // a particle's cell or the bottom/top domain edge
        const int yy = gy + dy;
        if (yy < 0 || yy >= rows_) return true;
        return solid_[static_cast<std::size_t>(cell + dx * stride_ + dy)] >= 0;
    };
    const bool pinched = (blocked(0, 1) && blocked(0, -1)) || (blocked(1, 0) && blocked(-1, 0));
    const int sx2 = lx - cx[i], sy2 = gy - cy[i];
    const int c2 = cell - cx[i] * stride_ - cy[i];
    const bool second =
        sx2 >= -1 && sx2 <= nx && sy2 >= 0 && sy2 < rows_ && solid_[static_cast<std::size_t>(c2)] < 0;
    l.flags = static_cast<std::uint8_t>((pinched ? kPinched : 0) | (second ? kSecond : 0));
    out.push_back(l);
    linkDiscs_.push_back(disc);
}

// Per column the rows a circle covers are an interval (the chord), found from sqrt and then
// settled by the exact test |x - X|^2 < R^2 at its ends; clipped to [0, ny).
void SolidCoupling::computeSpan(int k) {
    const Disc& d = discs_[static_cast<std::size_t>(k)];
    Span& sp = spans_[static_cast<std::size_t>(k)];
    sp.x0 = static_cast<int>(std::floor(d.x - d.r)) - 1;
    const int x1 = static_cast<int>(std::ceil(d.x + d.r)) + 1;
    // a circle whose span and dirty box (two more cells) miss this frame's map has no columns here
    // (a block sees every particle of its rank)
    const int boxLo = static_cast<int>(std::floor(d.y - d.r)) - 2,
              boxHi = static_cast<int>(std::ceil(d.y + d.r)) + 2;
    if (x1 + 1 < frame_.x0 - 1 || sp.x0 - 1 > frame_.x0 + frame_.nx || boxHi < frame_.y0 + rowLo_ ||
        boxLo > frame_.y0 + rowHi_) {
        sp.lo.clear();
        sp.hi.clear();
        return;
    }
    sp.lo.assign(static_cast<std::size_t>(x1 - sp.x0 + 1), 1);
    sp.hi.assign(sp.lo.size(), 0); // empty: lo > hi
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
        sp.lo[static_cast<std::size_t>(gx - sp.x0)] = std::max(ya, 0);
        sp.hi[static_cast<std::size_t>(gx - sp.x0)] = std::min(yb, rows_ - 1);
    }
}

void SolidCoupling::dirtyRange(int gxa, int gxb, int ya, int yb) {
    const int a = std::max(gxa - frame_.x0, -1), b = std::min(gxb - frame_.x0, frame_.nx);
    ya = std::max(ya - frame_.y0, rowLo_); // local rows from here on
    yb = std::min(yb - frame_.y0, rowHi_);
    if (ya > yb) return;
    for (int lx = a; lx <= b; ++lx) {
        const std::size_t c = static_cast<std::size_t>(lx + 1);
        std::vector<Rows>& rows = dirtyRows_[c];
        if (!dirty_[c]) {
            dirtyNow_.push_back(lx + 1);
            dirty_[c] = 1;
            rows.clear();
        }
        // keep the column's row intervals sorted and disjoint (merge what overlaps or touches)
        Rows add{ya, yb};
        std::size_t k = 0;
        while (k < rows.size() && rows[k].hi + 1 < add.lo) ++k;
        std::size_t e = k;
        while (e < rows.size() && rows[e].lo <= add.hi + 1) {
            add.lo = std::min(add.lo, rows[e].lo);
            add.hi = std::max(add.hi, rows[e].hi);
            ++e;
        }
        if (e > k) {
            rows[k] = add;
            rows.erase(rows.begin() + static_cast<std::ptrdiff_t>(k + 1),
                       rows.begin() + static_cast<std::ptrdiff_t>(e));
        } else {
            rows.insert(rows.begin() + static_cast<std::ptrdiff_t>(k), add);
        }
    }
}

void SolidCoupling::dirtyDisc(const Disc& d, const Span& sp) {
    // two cells around the circle: links from, into, and with second nodes in changed cells
    dirtyRange(sp.x0 - 1, sp.x0 + static_cast<int>(sp.lo.size()), static_cast<int>(std::floor(d.y - d.r)) - 2,
               static_cast<int>(std::ceil(d.y + d.r)) + 2);
}

void SolidCoupling::markColumn(int lx) {
    for (const Rows& r : dirtyRows_[slot(lx)]) markRows(lx, r.lo, r.hi); // rows increasing
}

void SolidCoupling::markRows(int lx, int y0, int y1) {
    const int nx = frame_.nx, ny = frame_.ny, gx = frame_.x0 + lx, Y0 = frame_.y0;
    const int base = (lx + 1) * stride_ + 1;
    int* col = solid_.data() + base; // col[y], local row y in [-1, ny]
    for (int y = y0; y <= y1; ++y) {
        oldColumn_[static_cast<std::size_t>(y + 1)] = col[y];
        col[y] = -1;
    }
    // particles: a cell in two circles goes to the lower id
    for (int e = columnDiscStart_[slot(lx)]; e < columnDiscStart_[slot(lx) + 1]; ++e) {
        const int k = columnDiscs_[static_cast<std::size_t>(e)];
        const Span& sp = spans_[static_cast<std::size_t>(k)];
        const std::size_t j = static_cast<std::size_t>(gx - sp.x0);
        const std::int64_t id = discs_[static_cast<std::size_t>(k)].id;
        const int lo = std::max(sp.lo[j] - Y0, y0), hi = std::min(sp.hi[j] - Y0, y1);
        for (int y = lo; y <= hi; ++y) {
            int& owner = col[y];
            if (owner < 0 || id < discs_[static_cast<std::size_t>(owner)].id) owner = k;
        }
    }
    // rings: every cell outside the circle not taken by a particle is wall
    const int nDiscs = static_cast<int>(spans_.size());
    for (std::size_t g = 0; g < rings_.size(); ++g) {
        const int k = nDiscs + static_cast<int>(g);
        const Disc& d = discs_[static_cast<std::size_t>(k)];
        for (int y = y0; y <= y1; ++y) {
            const double ex = gx - d.x, ey = Y0 + y - d.y;
            if (ex * ex + ey * ey < d.r * d.r || col[y] >= 0) continue;
            col[y] = k;
        }
    }
    // compare with the last map, rows increasing
    const bool ownColumn = lx >= 0 && lx < nx;
    int change = 0;
    for (int y = y0; y <= y1; ++y) {
        const int before = oldColumn_[static_cast<std::size_t>(y + 1)], now = col[y];
        const bool own = ownColumn && y >= 0 && y < ny;
        if (own) change += (now >= 0) - (before >= 0);
        if (before < 0 && now >= 0 && own) {
            ++stats_.covered;
            coveredNow_.push_back({base + y, lx, y, now}); // its mass: bookCovered
        } else if (before >= 0 && now < 0) {
            const SolidCell s{base + y, lx, y, before};
            if (!own) { // a ghost cell: refilled by the block owning it
                ghostCells_.push_back({lx, y});
                continue;
            }
            if (lx == 0 || lx == nx - 1)
                lateRefill_.push_back(s);
            else
                earlyRefill_.push_back(s);
            if (lx == 0 || lx == nx - 1 || y == 0 || y == ny - 1) edgeCells_.push_back({lx, y});
        }
    }
    stats_.solidCells += change; // this frame's cells (not the ghosts)
}

void SolidCoupling::linkRows(int k, int gx, int& ylo, int& yhi) const {
    const Span& sp = spans_[static_cast<std::size_t>(k)];
    const int ncol = static_cast<int>(sp.lo.size()), j = gx - sp.x0;
    ylo = rows_;
    yhi = -1;
    for (int jj = std::max(j - 1, 0); jj <= std::min(j + 1, ncol - 1); ++jj)
        if (sp.lo[static_cast<std::size_t>(jj)] <= sp.hi[static_cast<std::size_t>(jj)]) {
            ylo = std::min(ylo, sp.lo[static_cast<std::size_t>(jj)] - 1);
            yhi = std::max(yhi, sp.hi[static_cast<std::size_t>(jj)] + 1);
        }
    ylo = std::max(ylo, 0);
    yhi = std::min(yhi, rows_ - 1);
}

double SolidCoupling::wallDistance(const Disc& d, bool ring, int gx, int gy, int i) {
    const double px = gx - d.x, py = gy - d.y;
    const double a = cx[i] * cx[i] + cy[i] * cy[i];
    const double b = 2.0 * (cx[i] * px + cy[i] * py);
    const double cc = px * px + py * py - d.r * d.r;
    const double disc = std::max(0.0, b * b - 4.0 * a * cc);
    if (!ring) // first crossing of the ray x_f + t c_i with the circle, t in (0, 1]
        return std::clamp((-b - std::sqrt(disc)) / (2.0 * a), 1e-6, 1.0);
    return std::clamp((-b + std::sqrt(disc)) / (2.0 * a), 1e-6, 1.0); // a ring's wall: the ray leaves it
}

// The links of a fluid cell: one per direction whose neighbour is solid (a particle's circle: the
// first crossing of the ray with it; a ring: the ray leaves the circle), in direction order.
void SolidCoupling::linkCell(std::vector<Link>& out, int lx, int y) {
    const int gx = frame_.x0 + lx, gy = frame_.y0 + y;
    const int c = (lx + 1) * stride_ + y + 1;
    if (solid_[static_cast<std::size_t>(c)] >= 0) return;
    const int nDiscs = static_cast<int>(spans_.size());
    for (int i = 1; i < Q; ++i) {
        const int sy = gy + cy[i];
        if (sy < 0 || sy >= rows_) continue;
        const int k = solid_[static_cast<std::size_t>(c + cx[i] * stride_ + cy[i])];
        if (k < 0) continue;
        addLink(out, k, c, lx, gy, i,
                wallDistance(discs_[static_cast<std::size_t>(k)], k >= nDiscs, gx, gy, i));
    }
}

// The links from the column's fluid cells, rows increasing, then directions: each (particle,
// column) force sum runs over its links in (row, direction) order, and the fill walks up the
// column as the kernel does. Rows within one of a changed interval are built again (a link
// depends on the cells one row and one column around it, and a change marks its columns' rows
// two cells around it); the others keep their links. Then the column's partials: the discs with
// links here, in the order they first appear (a particle has one partial per column, so the order
// changes no sum).
void SolidCoupling::linkColumn(int lx) {
    const int ny = frame_.ny;
    std::vector<Link>& links = links_[static_cast<std::size_t>(lx)];
    std::vector<int>& parts = partials_[static_cast<std::size_t>(lx)];
    stats_.links -= static_cast<long>(links.size());
    oldLinks_.swap(links);
    links.clear();
    linkDiscs_.clear();
    oldParts_.assign(parts.begin(), parts.end());
    // the old links from..to are kept, with their discs
    auto keep = [&](std::vector<Link>::const_iterator from, std::vector<Link>::const_iterator to) {
        for (auto l = from; l != to; ++l) linkDiscs_.push_back(oldParts_[l->partial]);
        links.insert(links.end(), from, to);
    };
    std::size_t ol = 0;
    const std::vector<Rows>& dirty = dirtyRows_[slot(lx)];
    // the rows where a fluid cell can have a solid neighbour: the link rows of the circles that
    // meet this column or its neighbours (every row with a ring)
    const int gx = frame_.x0 + lx, Y0 = frame_.y0;
    nearRows_.assign(static_cast<std::size_t>(ny), rings_.empty() ? 0 : 1);
    if (rings_.empty())
        for (int e = columnDiscStart_[slot(lx)]; e < columnDiscStart_[slot(lx) + 1]; ++e) {
            int ylo, yhi;
            linkRows(columnDiscs_[static_cast<std::size_t>(e)], gx, ylo, yhi);
            ylo = std::max(ylo - Y0, 0);
            yhi = std::min(yhi - Y0, ny - 1);
            if (ylo <= yhi) std::fill(nearRows_.begin() + ylo, nearRows_.begin() + yhi + 1, std::uint8_t{1});
        }
    for (std::size_t r = 0; r < dirty.size();) { // the changed intervals, one row wider, merged
        const int a = std::max(dirty[r].lo - 1, 0);
        int b = std::min(dirty[r].hi + 1, ny - 1);
        for (++r; r < dirty.size() && std::max(dirty[r].lo - 1, 0) <= b; ++r)
            b = std::max(b, std::min(dirty[r].hi + 1, ny - 1));
        if (a > b) continue;
        const int ca = cellOf(lx, frame_.y0 + a), cb = cellOf(lx, frame_.y0 + b);
        // the old links below the interval are kept, those in it built again
        const auto first = oldLinks_.cbegin() + static_cast<std::ptrdiff_t>(ol);
        const auto keepEnd =
            std::lower_bound(first, oldLinks_.cend(), ca, [](const Link& l, int c) { return l.cell < c; });
        keep(first, keepEnd);
        ol = static_cast<std::size_t>(
            std::upper_bound(keepEnd, oldLinks_.cend(), cb, [](int c, const Link& l) { return c < l.cell; }) -
            oldLinks_.cbegin());
        for (int y = a; y <= b; ++y)
            if (nearRows_[static_cast<std::size_t>(y)]) linkCell(links, lx, y);
    }
    keep(oldLinks_.cbegin() + static_cast<std::ptrdiff_t>(ol), oldLinks_.cend());
    // the partials: the discs with links in this column (a change of them, or on a block of
    // their links, lists the step's partials again)
    parts.clear();
    for (std::size_t j = 0; j < links.size(); ++j) {
        const int k = linkDiscs_[j];
        int& slotOf = discSlot_[static_cast<std::size_t>(k)];
        if (slotOf < 0) {
            slotOf = static_cast<int>(parts.size());
            parts.push_back(k);
        }
        if (slotOf > 65535)
            throw std::logic_error("SolidCoupling: more than 65536 particles with links in one column");
        links[j].partial = static_cast<std::uint16_t>(slotOf);
    }
    for (const int k : parts) discSlot_[static_cast<std::size_t>(k)] = -1;
    stats_.links += static_cast<long>(links.size());
    if (parts != oldParts_ || frame_.y0 > 0 || frame_.ny < rows_) partialsChanged_ = true;
}

void SolidCoupling::restore(dem::ParticleStore& p, const PopulationField<D2Q9>& f, long layout,
                            const std::vector<MappedDisc>& discs, const std::vector<double>& coveredMass,
                            const std::vector<double>& refilledMass) {
    if (static_cast<int>(discs.size()) != p.size() || stats_.remaps != 0 ||
        coveredMass.size() != stats_.coveredMass.size() || refilledMass.size() != stats_.refilledMass.size())
        throw std::logic_error("SolidCoupling::restore: sizes differ or the map was already made");
    restoring_ = &discs;
    remap(p, f, layout);
    restoring_ = nullptr;
    stats_.covered = stats_.refilled = 0;
    stats_.coveredMass = coveredMass;
    stats_.refilledMass = refilledMass;
}

// The map in four steps: the discs where the particles are (or where they were mapped, within the
// tolerance), the columns that must be mapped again, those columns marked (solid cells, covered
// mass, refills) and their links rebuilt, then the step's per-(particle, column) partials
// (remapAhead); then the mass of the newly covered cells (bookCovered).
void SolidCoupling::remap(dem::ParticleStore& p, const PopulationField<D2Q9>& f, long layout) {
    remapAhead(p, layout);
    bookCovered(f);
}

void SolidCoupling::remapAhead(dem::ParticleStore& p, long layout) {
    const int n = p.size();
    ++stats_.remaps;
    // the first map is made afresh; after a change of the store's layout (a neighbour build:
    // migration, new ghosts, a new order) the map is carried over to the new local indices by id
    // and only the circles that moved, came or went are mapped again
    const bool full = stats_.remaps == 1;
    const bool relayout = !full && layout != mappedLayout_;
    if (!full && !relayout) {
        bool same = static_cast<int>(mappedIds_.size()) == n;
        for (int k = 0; k < n && same; ++k) same = mappedIds_[static_cast<std::size_t>(k)] == p.id[k];
        if (!same)
            throw std::logic_error("SolidCoupling::remap: the particle store changed without a new layout");
    }
    mappedLayout_ = layout;
    if (relayout) {
        carryOver(p);
    } else {
        placeDiscs(p, full);
        findDirtyColumns(p, full);
    }
    coveredNow_.clear();
    std::fill(done_.begin(), done_.end(), 0);
    markAndLink();
    updateDistances();
    listPartials();
}

void SolidCoupling::bookCovered(const PopulationField<D2Q9>& f) {
    for (const SolidCell& s : coveredNow_)
        stats_.coveredMass[static_cast<std::size_t>(s.lx * frame_.ny + s.y)] += density(f, s.cell);
    coveredNow_.clear();
}

void SolidCoupling::planAhead() {
    const int nx = frame_.nx;
    std::fill(ahead_.begin(), ahead_.end(), 0);
    if (frame_.y0 > 0 || frame_.ny < rows_) return; // a block cutting columns
    for (int lx = kEdgeWidth; lx < nx - kEdgeWidth; ++lx)
        ahead_[static_cast<std::size_t>(lx)] = !links_[static_cast<std::size_t>(lx)].empty();
    // a fill of column lx reads and writes cells of columns lx - 1 .. lx + 1
    auto keepOut = [&](int column) {
        for (int lx = std::max(column - 1, 0); lx <= std::min(column + 1, nx - 1); ++lx)
            ahead_[static_cast<std::size_t>(lx)] = 0;
    };
    for (const SolidCell& s : earlyRefill_) keepOut(s.lx);
    for (const SolidCell& s : lateRefill_) keepOut(s.lx);
    for (const SolidCell& s : coveredNow_) keepOut(s.lx);
    for (int c : watched_)
        if (solid_[static_cast<std::size_t>(c)] >= 0) keepOut(c / stride_ - 1);
}

SolidCoupling::Disc SolidCoupling::placed(dem::ParticleStore& p, int k) const {
    // global lattice coordinates (cell centres at integers) and lattice units. The circle stays
    // where it was last placed until the centre has moved more than the tolerance; that place
    // travels with the grain in the store (mapX, mapY: migration and ghosts carry it at every
    // neighbour build), so every rank, at any rank count and across layouts, places it alike
    const double toLattice = units_.velocityToLattice(1.0);
    Disc d;
    d.x = units_.positionToLattice(p.x[k]);
    d.y = units_.positionToLattice(p.y[k]);
    d.r = units_.lengthToLattice(ratio_ * p.r[k]);
    d.ux = p.vx[k] * toLattice;
    d.uy = p.vy[k] * toLattice;
    d.w = units_.angularVelocityToLattice(p.w[k]);
    d.id = p.id[k];
    const double hx = p.mapX[k], hy = p.mapY[k];
    if (std::isfinite(hx) && std::isfinite(hy)) {
        const double ex = d.x - hx, ey = d.y - hy;
        if (ex * ex + ey * ey <= tolerance_ * tolerance_) {
            d.x = hx;
            d.y = hy;
        }
    }
    if (restoring_) {
        const MappedDisc& m = (*restoring_)[static_cast<std::size_t>(k)];
        d.x = m.x;
        d.y = m.y;
        d.ux = m.ux;
        d.uy = m.uy;
        d.w = m.w;
    }
    p.mapX[k] = d.x;
    p.mapY[k] = d.y;
    return d;
}

void SolidCoupling::placeRings() {
    // fixed rings (solid outside a circle) as pseudo discs after the particles, ids -1, -2, ...
    for (std::size_t g = 0; g < rings_.size(); ++g)
        discs_.push_back({units_.positionToLattice(rings_[g][0]), units_.positionToLattice(rings_[g][1]),
                          units_.lengthToLattice(rings_[g][2]), 0.0, 0.0, 0.0,
                          -1 - static_cast<std::int64_t>(g)});
}

void SolidCoupling::placeDiscs(dem::ParticleStore& p, bool full) {
    const int n = p.size();
    // the discs where the particles are; the last map's discs give the wall velocity of the
    // cells they uncover
    previousDiscs_.swap(discs_);
    discs_.resize(static_cast<std::size_t>(n));
    if (full) { // every disc now; the candidates are chosen below
        candidates_.resize(static_cast<std::size_t>(n));
        for (int k = 0; k < n; ++k) candidates_[static_cast<std::size_t>(k)] = k;
    }
    for (int k : candidates_) discs_[static_cast<std::size_t>(k)] = placed(p, k);
    placeRings();
}

void SolidCoupling::chooseCandidates(int n) {
    // a block looks only at the discs that can reach it before the next layout (they move less
    // than the margin in between); without a margin at all
    seen_.assign(static_cast<std::size_t>(n), 1);
    candidates_.resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) candidates_[static_cast<std::size_t>(k)] = k;
    if (margin_ < 0.0) return;
    candidates_.clear();
    for (int k = 0; k < n; ++k) {
        const Disc& d = discs_[static_cast<std::size_t>(k)];
        const double reach = d.r + 3.0 + margin_;
        const bool near = d.x + reach >= frame_.x0 - 1 && d.x - reach <= frame_.x0 + frame_.nx &&
                          d.y + reach >= frame_.y0 + rowLo_ && d.y - reach <= frame_.y0 + rowHi_;
        seen_[static_cast<std::size_t>(k)] = near;
        if (near) candidates_.push_back(k);
    }
}

void SolidCoupling::movedDisc(int k) {
    ++stats_.discsMoved;
    // the load balance counts the map's work where the circle is
    const Disc& d = discs_[static_cast<std::size_t>(k)];
    const int lx = static_cast<int>(std::lround(d.x)) - frame_.x0;
    const int ly = static_cast<int>(std::lround(d.y)) - frame_.y0;
    if (lx >= 0 && lx < frame_.nx && ly >= 0 && ly < frame_.ny)
        movedPerColumn_[static_cast<std::size_t>(lx)] += 1.0;
}

// A new layout: the same particles (most of them) under new local indices. The last map's discs,
// spans, solid cells, links and partials are renumbered by id; a particle no longer among this
// frame's candidates keeps its old disc after the rings (previousDiscs_, for the refill of the
// cells it uncovers) until its place is marked again; then the circles that moved, came or went
// are marked as in any step. The result is the map built afresh (TestSolidCoupling).
void SolidCoupling::carryOver(dem::ParticleStore& p) {
    const int n = p.size(), nOld = static_cast<int>(mappedIds_.size());
    const int rings = static_cast<int>(rings_.size());
    std::vector<Disc> old;
    old.swap(discs_);
    std::vector<Span> oldSpans;
    oldSpans.swap(spans_);
    std::vector<std::uint8_t> oldSeen;
    oldSeen.swap(seen_);
    // the old index of each id (the last map's candidates only: the others had no disc here)
    std::int64_t maxId = 0;
    for (int k = 0; k < n; ++k) maxId = std::max(maxId, p.id[k]);
    for (int o = 0; o < nOld; ++o) maxId = std::max(maxId, mappedIds_[static_cast<std::size_t>(o)]);
    oldIndexOfId_.assign(static_cast<std::size_t>(maxId) + 1, -1);
    for (int o = 0; o < nOld; ++o)
        if (oldSeen[static_cast<std::size_t>(o)])
            oldIndexOfId_[static_cast<std::size_t>(mappedIds_[static_cast<std::size_t>(o)])] = o;
    // the discs now, and this frame's candidates among them
    discs_.resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) discs_[static_cast<std::size_t>(k)] = placed(p, k);
    placeRings();
    chooseCandidates(n);
    // old index -> new index; the last map's discs in the new numbering, those gone after the rings
    renumber_.assign(static_cast<std::size_t>(nOld + rings), -1);
    previousDiscs_.assign(static_cast<std::size_t>(n + rings), Disc{});
    std::vector<int> from(static_cast<std::size_t>(n), -1);
    for (int k : candidates_) {
        const int o = oldIndexOfId_[static_cast<std::size_t>(p.id[k])];
        if (o < 0) continue;
        from[static_cast<std::size_t>(k)] = o;
        renumber_[static_cast<std::size_t>(o)] = k;
        previousDiscs_[static_cast<std::size_t>(k)] = old[static_cast<std::size_t>(o)];
    }
    for (int g = 0; g < rings; ++g) {
        renumber_[static_cast<std::size_t>(nOld + g)] = n + g;
        previousDiscs_[static_cast<std::size_t>(n + g)] = old[static_cast<std::size_t>(nOld + g)];
    }
    std::vector<int> gone;
    for (int o = 0; o < nOld; ++o)
        if (oldSeen[static_cast<std::size_t>(o)] && renumber_[static_cast<std::size_t>(o)] < 0) {
            renumber_[static_cast<std::size_t>(o)] = static_cast<int>(previousDiscs_.size());
            previousDiscs_.push_back(old[static_cast<std::size_t>(o)]);
            gone.push_back(o);
        }
    for (int& owner : solid_)
        if (owner >= 0) owner = renumber_[static_cast<std::size_t>(owner)];
    for (std::size_t lx = 0; lx < links_.size(); ++lx) {
        for (int& k : partials_[lx]) k = renumber_[static_cast<std::size_t>(k)];
    }
    partialsChanged_ = true; // their local indices
    // the columns to mark again: around the circles that moved, came or went
    for (int c : dirtyBefore_) dirty_[static_cast<std::size_t>(c)] = 0;
    dirtyNow_.clear();
    spans_.resize(static_cast<std::size_t>(n));
    for (int k : candidates_) {
        const int o = from[static_cast<std::size_t>(k)];
        const Disc& d = discs_[static_cast<std::size_t>(k)];
        if (o >= 0) {
            const Disc& b = old[static_cast<std::size_t>(o)];
            if (b.x == d.x && b.y == d.y && b.r == d.r) {
                spans_[static_cast<std::size_t>(k)] = std::move(oldSpans[static_cast<std::size_t>(o)]);
                continue;
            }
            moved(k, b, oldSpans[static_cast<std::size_t>(o)]);
            continue;
        }
        movedDisc(k); // came: only its new place
        computeSpan(k);
        dirtyDisc(d, spans_[static_cast<std::size_t>(k)]);
    }
    for (int o : gone) dirtyDisc(old[static_cast<std::size_t>(o)], oldSpans[static_cast<std::size_t>(o)]);
    std::sort(dirtyNow_.begin(), dirtyNow_.end());
    stats_.columnsRemapped += static_cast<long>(dirtyNow_.size());
    mappedIds_.assign(p.id.begin(), p.id.begin() + n);
}

void SolidCoupling::findDirtyColumns(const dem::ParticleStore& p, bool full) {
    const int nx = frame_.nx;
    const int n = p.size();
    // which columns to map again: all the first time, else those around the discs that moved
    // (old and new place, one more column for the links)
    for (int lx : dirtyBefore_) dirty_[static_cast<std::size_t>(lx)] = 0;
    dirtyNow_.clear();
    if (full) {
        ++stats_.fullRemaps;
        mappedIds_.assign(p.id.begin(), p.id.begin() + n);
        spans_.resize(static_cast<std::size_t>(n));
        for (int k = 0; k < n; ++k) computeSpan(k);
        dirtyRange(frame_.x0 - 1, frame_.x0 + nx, frame_.y0 + rowLo_, frame_.y0 + rowHi_);
        chooseCandidates(n);
    } else {
        for (int k : candidates_) {
            const Disc& d = discs_[static_cast<std::size_t>(k)];
            const Disc& o = previousDiscs_[static_cast<std::size_t>(k)];
            if (d.x == o.x && d.y == o.y && d.r == o.r) continue;
            const Span& sp = spans_[static_cast<std::size_t>(k)];
            oldSpan_.x0 = sp.x0;
            oldSpan_.lo = sp.lo;
            oldSpan_.hi = sp.hi;
            moved(k, o, oldSpan_);
        }
        std::sort(dirtyNow_.begin(), dirtyNow_.end());
    }
    stats_.columnsRemapped += static_cast<long>(dirtyNow_.size());
}

void SolidCoupling::moved(int k, const Disc& was, const Span& wasSpan) {
    movedDisc(k);
    computeSpan(k);
    const Span& now = spans_[static_cast<std::size_t>(k)];
    if (sameCells(wasSpan, now)) { // the same cells: only its links' wall distances change
        newDistances_.push_back(k);
        return;
    }
    dirtyDisc(was, wasSpan);                             // its old place
    dirtyDisc(discs_[static_cast<std::size_t>(k)], now); // and the new one
}

bool SolidCoupling::sameCells(const Span& a, const Span& b) {
    // the covered rows of every column either span names (a column outside one's range covers none)
    const int x0 = std::min(a.x0, b.x0);
    const int x1 = std::max(a.x0 + static_cast<int>(a.lo.size()), b.x0 + static_cast<int>(b.lo.size()));
    auto rows = [](const Span& s, int gx, int& lo, int& hi) {
        const int j = gx - s.x0;
        lo = 1;
        hi = 0;
        if (j < 0 || j >= static_cast<int>(s.lo.size())) return;
        lo = s.lo[static_cast<std::size_t>(j)];
        hi = s.hi[static_cast<std::size_t>(j)];
    };
    for (int gx = x0; gx < x1; ++gx) {
        int la, ha, lb, hb;
        rows(a, gx, la, ha);
        rows(b, gx, lb, hb);
        const bool emptyA = la > ha, emptyB = lb > hb;
        if (emptyA != emptyB || (!emptyA && (la != lb || ha != hb))) return false;
    }
    return true;
}

void SolidCoupling::updateDistances() {
    // a circle that moved but covers the same cells keeps its solid cells, links, partials and
    // refills; its links (in the link rows of its columns, one column around) get the wall
    // distance of its new place, computed as a fresh map would
    const int nDiscs = static_cast<int>(spans_.size());
    for (const int k : newDistances_) {
        const Span& sp = spans_[static_cast<std::size_t>(k)];
        if (sp.lo.empty()) continue;
        const Disc& d = discs_[static_cast<std::size_t>(k)];
        for (int gx = sp.x0; gx < sp.x0 + static_cast<int>(sp.lo.size()); ++gx) {
            const int lx = gx - frame_.x0;
            if (lx < 0 || lx >= frame_.nx) continue;
            int ylo, yhi;
            linkRows(k, gx, ylo, yhi);
            std::vector<Link>& links = links_[static_cast<std::size_t>(lx)];
            const std::vector<int>& parts = partials_[static_cast<std::size_t>(lx)];
            const int clo = cellOf(lx, ylo), chi = cellOf(lx, yhi);
            auto l = std::lower_bound(links.begin(), links.end(), clo,
                                      [](const Link& a, int c) { return a.cell < c; });
            for (; l != links.end() && l->cell <= chi; ++l)
                if (parts[l->partial] == k) l->q = wallDistance(d, k >= nDiscs, gx, rowOf(lx, l->cell), l->i);
        }
    }
    stats_.distancesOnly += static_cast<long>(newDistances_.size());
    newDistances_.clear();
}

void SolidCoupling::markAndLink() {
    const int nx = frame_.nx;
    // "was solid" = solid in the last map, kept exact in every column changed now or last time
    // (elsewhere the map has not changed since)
    auto remember = [&](int column, const std::vector<Rows>& rows) {
        const std::size_t base = static_cast<std::size_t>(column) * static_cast<std::size_t>(stride_) + 1;
        for (const Rows& r : rows)
            for (int gy = r.lo; gy <= r.hi; ++gy)
                wasSolid_[base + static_cast<std::size_t>(gy)] =
                    solid_[base + static_cast<std::size_t>(gy)] >= 0;
    };
    for (int column : dirtyBefore_) remember(column, previousRows_[static_cast<std::size_t>(column)]);
    for (int column : dirtyNow_) remember(column, dirtyRows_[static_cast<std::size_t>(column)]);
    earlyRefill_.clear();
    lateRefill_.clear();
    edgeCells_.clear();
    ghostCells_.clear();
    if (!dirtyNow_.empty()) {
        // the discs whose span meets each column [-1, nx] (CSR, disc order)
        columnDiscStart_.assign(static_cast<std::size_t>(nx) + 3, 0);
        auto clip = [&](const Span& sp, int& a, int& b) {
            a = std::max(sp.x0 - frame_.x0, -1) + 1;
            b = std::min(sp.x0 + static_cast<int>(sp.lo.size()) - 1 - frame_.x0, nx) + 1;
        };
        for (int k : candidates_) { // the others have no span here
            int a, b;
            clip(spans_[static_cast<std::size_t>(k)], a, b);
            for (int c = a; c <= b; ++c) ++columnDiscStart_[static_cast<std::size_t>(c) + 1];
        }
        for (std::size_t c = 1; c < columnDiscStart_.size(); ++c)
            columnDiscStart_[c] += columnDiscStart_[c - 1];
        columnDiscs_.resize(static_cast<std::size_t>(columnDiscStart_.back()));
        std::vector<int>& fill = scratch_;
        fill.assign(columnDiscStart_.begin(), columnDiscStart_.end() - 1);
        for (int k : candidates_) { // the others have no span here
            int a, b;
            clip(spans_[static_cast<std::size_t>(k)], a, b);
            for (int c = a; c <= b; ++c)
                columnDiscs_[static_cast<std::size_t>(fill[static_cast<std::size_t>(c)]++)] = k;
        }
        const std::size_t numbers =
            std::max(discs_.size(), previousDiscs_.size()); // with the gone after the rings
        if (discSlot_.size() < numbers) discSlot_.resize(numbers, -1);
        for (int column : dirtyNow_) markColumn(column - 1);
        for (int column : dirtyNow_)
            if (column >= 1 && column <= nx) linkColumn(column - 1);
        // refills in cell order (columns increasing: dirtyNow_ is sorted; rows increasing)
    }
    for (int column : dirtyNow_)
        previousRows_[static_cast<std::size_t>(column)] = dirtyRows_[static_cast<std::size_t>(column)];
    dirtyBefore_.swap(dirtyNow_);
}

void SolidCoupling::listPartials() {
    const int nx = frame_.nx;
    if (!partialsChanged_) { // the same partials as in the last step: their sums start again
        for (ColumnForce& p : forces_) p.fx = p.fy = p.t = 0.0;
        return;
    }
    partialsChanged_ = false;
    // the step's partial forces, column by column; their discs; the split ones (a block's column
    // whose links for that disc may continue above or below it) and where their terms go
    std::size_t total = 0;
    for (int lx = 0; lx < nx; ++lx) {
        partialOffset_[static_cast<std::size_t>(lx)] = static_cast<int>(total);
        total += partials_[static_cast<std::size_t>(lx)].size();
    }
    partialOffset_[static_cast<std::size_t>(nx)] = static_cast<int>(total);
    forces_.resize(total);
    partialSplit_.assign(total, 0);
    partialLoadStart_.assign(total, 0);
    partialLoadCount_.assign(total, 0);
    partialTermsDone_.resize(total);
    int terms = 0;
    const bool cutsColumns = frame_.y0 > 0 || frame_.ny < rows_; // a block (a strip holds whole columns)
    std::vector<int>& count = scratch_;                          // links per partial of a column (blocks)
    for (int lx = 0; lx < nx; ++lx) {
        const std::size_t first = static_cast<std::size_t>(partialOffset_[static_cast<std::size_t>(lx)]);
        const int gx = frame_.x0 + lx;
        const std::vector<int>& parts = partials_[static_cast<std::size_t>(lx)];
        for (std::size_t part = 0; part < parts.size(); ++part) {
            const int k = parts[part];
            const std::int64_t id = discs_[static_cast<std::size_t>(k)].id;
            forces_[first + part] = {id, gx, id < 0 ? -1 : k, 0.0, 0.0, 0.0};
        }
        columnSplit_[static_cast<std::size_t>(lx)] = 0;
        if (!cutsColumns) continue;
        count.assign(parts.size(), 0);
        for (const Link& l : links_[static_cast<std::size_t>(lx)])
            ++count[static_cast<std::size_t>(l.partial)];
        for (std::size_t part = 0; part < parts.size(); ++part) {
            const int k = parts[part];
            if (discs_[static_cast<std::size_t>(k)].id < 0) continue;
            int ylo, yhi;
            linkRows(k, gx, ylo, yhi);
            if (ylo >= frame_.y0 && yhi < frame_.y0 + frame_.ny) continue;
            partialSplit_[first + part] = 1;
            partialLoadStart_[first + part] = terms;
            partialLoadCount_[first + part] = count[part];
            terms += count[part];
            columnSplit_[static_cast<std::size_t>(lx)] = 1;
        }
    }
    linkLoads_.resize(static_cast<std::size_t>(terms));
}

void SolidCoupling::refill(PopulationField<D2Q9>& f, const std::vector<SolidCell>& cells) {
    for (const SolidCell& s : cells) {
        double rho = 0.0;
        int n = 0;
        const int lx = s.lx, gy = frame_.y0 + s.y;
        const Disc& d = previousDiscs_[static_cast<std::size_t>(s.owner)]; // it covered the cell
        const double ux = d.ux - d.w * (gy - d.y), uy = d.uy + d.w * (frame_.x0 + lx - d.x);
        // the outward normal of the circle that left the cell, for the extrapolated refill
        const double ex = frame_.x0 + lx - d.x, ey = gy - d.y;
        int along = -1;       // the fluid neighbour nearest that normal
        double best = -1e300; // its cosine
        for (int i = 1; i < Q; ++i) {
            // fluid neighbours in the domain (a ghost cell of a wall, inlet or outlet holds only
            // the populations its rule writes); a ghost cell is [-1, nx] x [-1, ny] locally
            const int nbx = lx + cx[i], nby = gy + cy[i];
            if (nbx < -1 || nbx > frame_.nx || nby < 0 || nby >= rows_) continue;
            if ((nbx == -1 && frame_.leftIsDomainEdge) || (nbx == frame_.nx && frame_.rightIsDomainEdge))
                continue;
            const int nb = s.cell + cx[i] * stride_ + cy[i];
            if (solid_[static_cast<std::size_t>(nb)] >= 0 || wasSolid_[static_cast<std::size_t>(nb)])
                continue;
            rho += density(f, nb);
            ++n;
            const double cosine =
                (cx[i] * ex + cy[i] * ey) / std::sqrt(static_cast<double>(cx[i] * cx[i] + cy[i] * cy[i]));
            if (cosine > best) {
                best = cosine;
                along = nb;
            }
        }
        rho = n > 0 ? rho / n : 1.0;
        if (refillMode_ == Refill::Extrapolated && along >= 0) {
            double rn, jx, jy;
            f.moments(along, rn, jx, jy);
            double fneq[Q];
            for (int i = 0; i < Q; ++i) fneq[i] = f.dir(i)[along] - equilibrium(i, rn, jx / rn, jy / rn);
            for (int i = 0; i < Q; ++i) f.dir(i)[s.cell] = equilibrium(i, rho, ux, uy) + fneq[i];
        } else {
            for (int i = 0; i < Q; ++i) f.dir(i)[s.cell] = equilibrium(i, rho, ux, uy);
        }
        ++stats_.refilled;
        stats_.refilledMass[static_cast<std::size_t>(lx * frame_.ny + s.y)] += rho;
    }
}

namespace {
// per direction, what a link fill needs of it: the velocity as doubles, -6 w_i (the moving-wall
// term) and 2 w_i c_i (the momentum of fluid at rest), the same values the formulas compute
struct DirectionTerms {
    double cx[Q], cy[Q], wall[Q], restX[Q], restY[Q];
    constexpr DirectionTerms() : cx(), cy(), wall(), restX(), restY() {
        for (int i = 0; i < Q; ++i) {
            cx[i] = d2q9::cx[i];
            cy[i] = d2q9::cy[i];
            wall[i] = -6.0 * w[i];
            restX[i] = 2.0 * w[i] * d2q9::cx[i];
            restY[i] = 2.0 * w[i] * d2q9::cy[i];
        }
    }
};
constexpr DirectionTerms kDirection;
} // namespace

template <bool Record> void SolidCoupling::fillColumnT(PopulationField<D2Q9>& f, int lx) {
    const int stride = stride_;
    const double gx = frame_.x0 + lx;
    const int offset = partialOffset_[static_cast<std::size_t>(lx)];
    if constexpr (Record) // each split partial's terms in its links' order
        for (int p = offset; p < partialOffset_[static_cast<std::size_t>(lx) + 1]; ++p)
            partialTermsDone_[static_cast<std::size_t>(p)] = 0;
    double* dir[Q];
    int toSolid[Q];
    for (int i = 0; i < Q; ++i) {
        dir[i] = f.dir(i);
        toSolid[i] = cx[i] * stride + cy[i];
    }
    const DirectionTerms& D = kDirection;
    const std::vector<Link>& links = links_[static_cast<std::size_t>(lx)];
    const int* parts = partials_[static_cast<std::size_t>(lx)].data();
    const int rowBase = frame_.y0 - (lx + 1) * stride - 1; // a cell's global row: cell + rowBase
    const Disc* discs = discs_.data();
    ColumnForce* forces = forces_.data() + offset;
    const std::size_t n = links.size();
    const Link* ls = links.data();
    constexpr std::size_t kAhead = 12; // the populations a link reads are rarely in cache: prefetch
    for (std::size_t k = 0; k < n; ++k) {
        if (k + kAhead < n) {
            const Link& a = ls[k + kAhead];
            __builtin_prefetch(dir[a.i] + a.cell);
            __builtin_prefetch(dir[opp[a.i]] + a.cell);
            if (a.flags & kSecond) __builtin_prefetch(dir[a.i] + a.cell - toSolid[a.i]);
        }
        const Link& l = ls[k];
        const int i = l.i, o = opp[i];
        const double cxi = D.cx[i], cyi = D.cy[i], q = l.q;
        const Disc& d = discs[parts[l.partial]];
        // wall point relative to the centre, and the wall velocity there
        const double rx = gx - d.x + q * cxi, ry = static_cast<double>(l.cell + rowBase) - d.y + q * cyi;
        const double uwx = d.ux - d.w * ry, uwy = d.uy + d.w * rx;
        const double fi = dir[i][l.cell];
        // 2 w rho0 (c_o . u_w) / c_s^2; none from a pinched cell (see the header)
        const double cu = (l.flags & kPinched) ? 0.0 : D.wall[i] * (cxi * uwx + cyi * uwy);
        double v;
        if (q >= 0.5)
            v = (fi + (2.0 * q - 1.0) * dir[o][l.cell] + cu) / (2.0 * q);
        else if (l.flags & kSecond)
            v = 2.0 * q * fi + (1.0 - 2.0 * q) * dir[i][l.cell - toSolid[i]] + cu;
        else
            v = fi + cu; // no second fluid node (thin gap, touching discs): half-way bounce-back
        dir[o][l.cell + toSolid[i]] = v;
        // Wen et al. (2014): F = (c_i - u_w) f_i^out - (c_o - u_w) f_o^in, with c_o = -c_i, less the
        // 2 w_i rho0 c_i of fluid at rest at the reference density: the ambient pressure rho0 c_s^2
        // cancels on a closed surface but not on a grain whose surface is cut by a neighbour or a wall
        // (no links there), where it would press touching grains together
        const double fx = (cxi - uwx) * fi + (cxi + uwx) * v - D.restX[i];
        const double fy = (cyi - uwy) * fi + (cyi + uwy) * v - D.restY[i];
        ColumnForce& out = forces[l.partial];
        const double t = rx * fy - ry * fx;
        out.fx += fx;
        out.fy += fy;
        out.t += t;
        if constexpr (Record) { // a split partial's terms, for the owner's sum in row order
            const std::size_t p = static_cast<std::size_t>(offset + l.partial);
            if (partialSplit_[p])
                linkLoads_[static_cast<std::size_t>(partialLoadStart_[p] + partialTermsDone_[p]++)] = {fx, fy,
                                                                                                       t};
        }
    }
}

void SolidCoupling::applyEarlyRefills(PopulationField<D2Q9>& f) {
    refill(f, earlyRefill_);
}

void SolidCoupling::fillEarlyColumns(PopulationField<D2Q9>& f, int x0, int x1) {
    x0 = std::max(x0, kEdgeWidth);
    x1 = std::min(x1, frame_.nx - kEdgeWidth);
    for (int lx = x0; lx < x1; ++lx) fillColumn(f, lx);
}

void SolidCoupling::applyLateRefills(PopulationField<D2Q9>& f) {
    refill(f, lateRefill_);
}

void SolidCoupling::applyLateLinks(PopulationField<D2Q9>& f) {
    const int nx = frame_.nx;
    for (int lx = 0; lx < nx; ++lx) {
        if (lx == kEdgeWidth && nx - kEdgeWidth > kEdgeWidth) lx = nx - kEdgeWidth; // skip the early columns
        fillColumn(f, lx);
    }
}

void SolidCoupling::paintSolid(std::vector<double>& rho, std::vector<double>& ux,
                               std::vector<double>& uy) const {
    for (int lx = 0; lx < frame_.nx; ++lx)
        for (int y = 0; y < frame_.ny; ++y) {
            const int owner = solid_[static_cast<std::size_t>((lx + 1) * stride_ + y + 1)];
            if (owner < 0) continue;
            const Disc& d = discs_[static_cast<std::size_t>(owner)];
            const int gy = frame_.y0 + y;
            const std::size_t k = static_cast<std::size_t>(y) * static_cast<std::size_t>(frame_.nx) +
                                  static_cast<std::size_t>(lx);
            rho[k] = 1.0;
            ux[k] = d.ux - d.w * (gy - d.y);
            uy[k] = d.uy + d.w * (frame_.x0 + lx - d.x);
        }
}

void SolidCoupling::settleSolid(PopulationField<D2Q9>& f) const {
    for (int lx = -1; lx <= frame_.nx; ++lx)
        for (int y = rowLo_; y <= rowHi_; ++y) {
            const int c = (lx + 1) * stride_ + y + 1;
            const int owner = solid_[static_cast<std::size_t>(c)];
            if (owner < 0) continue;
            const int gy = frame_.y0 + y;
            const Disc& d = discs_[static_cast<std::size_t>(owner)];
            const double ux = d.ux - d.w * (gy - d.y), uy = d.uy + d.w * (frame_.x0 + lx - d.x);
            for (int i = 0; i < Q; ++i) f.dir(i)[c] = equilibrium(i, 1.0, ux, uy);
        }
}

} // namespace lbdem::coupling
