#include "lbdem/dem/ParticleSystem.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace lbdem::dem {

namespace {
bool keyLess(const Pair& p, const Pair& q) {
    return p.lo < q.lo || (p.lo == q.lo && p.hi < q.hi);
}
} // namespace

ParticleSystem::ParticleSystem(const LawParams& laws, const WallSpec& walls, double density,
                               std::array<double, 2> gravity, double erosionThreshold, int rank)
    : laws_(laws), walls_(walls), store_(density), gravity_(gravity), erosionThreshold_(erosionThreshold),
      rank_(rank) {
    laws_.finalise();
}

// ---------------------------------------------------------------------------------------------
// Neighbour build: counting-sort the local particles into square cells of side >= cutoff and test
// each cell against itself and four of its neighbours (half stencil), O(N).
// The neighbour build, as LAMMPS keeps Neighbor apart from Pair: bin the particles in linked
// cells, find the candidate pairs in the cells' stencil, order them by key, carry the history of
// the surviving records (and the intact bonds stretched past the candidates' reach), and assign
// the reverse-communication slots of pairs with a ghost.
void ParticleSystem::buildPairs() {
    ParticleStore& s = store_;
    const int owned = s.owned();
    for (int i = 0; i < owned; ++i) {
        s.rank[i] = rank_;
        s.x0[i] = s.x[i];
        s.y0[i] = s.y[i];
    }
    binParticles();
    findCandidates();
    sortCandidates();
    carryHistory();
    assignReverseSlots();
}

void ParticleSystem::binParticles() {
    const ParticleStore& s = store_;
    const int n = s.size();
    ncx_ = ncy_ = 0;
    if (n == 0) return;
    {
        const double cell = cutoff();
        double xlo = s.x[0], xhi = s.x[0], ylo = s.y[0], yhi = s.y[0];
        for (int i = 1; i < n; ++i) {
            xlo = std::min(xlo, s.x[i]);
            xhi = std::max(xhi, s.x[i]);
            ylo = std::min(ylo, s.y[i]);
            yhi = std::max(yhi, s.y[i]);
        }
        // a particle gone to infinity (an unstable run) must stop the run here, not size the grid
        if (!std::isfinite(xhi - xlo) || !std::isfinite(yhi - ylo) || (xhi - xlo) / cell > 1e7 ||
            (yhi - ylo) / cell > 1e7)
            for (int i = 0; i < n; ++i)
                if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) ||
                    std::abs(s.x[i] - s.x[0]) > 1e7 * cell || std::abs(s.y[i] - s.y[0]) > 1e7 * cell)
                    throw std::runtime_error("unstable: particle " + std::to_string(s.id[i]) + " at (" +
                                             std::to_string(s.x[i]) + ", " + std::to_string(s.y[i]) +
                                             ") m at the neighbour build");
        const int ncx = ncx_ = std::max(1, static_cast<int>((xhi - xlo) / cell) + 1);
        const int ncy = ncy_ = std::max(1, static_cast<int>((yhi - ylo) / cell) + 1);
        cellStart_.assign(static_cast<std::size_t>(ncx) * ncy + 1, 0);
        cellOf_.resize(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) {
            const int cx = std::min(ncx - 1, static_cast<int>((s.x[i] - xlo) / cell));
            const int cy = std::min(ncy - 1, static_cast<int>((s.y[i] - ylo) / cell));
            cellOf_[i] = cx * ncy + cy;
            ++cellStart_[cellOf_[i] + 1];
        }
        std::partial_sum(cellStart_.begin(), cellStart_.end(), cellStart_.begin());
        cellItems_.resize(static_cast<std::size_t>(n));
        std::vector<int> fill(cellStart_.begin(), cellStart_.end() - 1);
        for (int i = 0; i < n; ++i) cellItems_[fill[cellOf_[i]]++] = i;
    }
}

void ParticleSystem::findCandidates() {
    const ParticleStore& s = store_;
    const int owned = s.owned();
    const int ncx = ncx_, ncy = ncy_;
    scratch_.clear();
    {
        auto consider = [&](int i, int j) {
            const bool oi = i < owned, oj = j < owned;
            if (!oi && !oj) return;
            const int ri = oi ? rank_ : s.rank[i], rj = oj ? rank_ : s.rank[j];
            if (std::min(ri, rj) != rank_) return; // the other rank owns this pair
            const double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i];
            const double reach = s.r[i] + s.r[j] + skin_;
            if (dx * dx + dy * dy >= reach * reach) return;
            Pair p;
            const bool iLow = s.id[i] < s.id[j];
            p.a = iLow ? i : j;
            p.b = iLow ? j : i;
            p.lo = s.id[p.a];
            p.hi = s.id[p.b];
            scratch_.push_back(p);
        };
        static constexpr int kStencil[4][2] = {{1, -1}, {1, 0}, {1, 1}, {0, 1}};
        for (int cx = 0; cx < ncx; ++cx)
            for (int cy = 0; cy < ncy; ++cy) {
                const int c = cx * ncy + cy;
                for (int u = cellStart_[c]; u < cellStart_[c + 1]; ++u) {
                    const int i = cellItems_[u];
                    for (int v = u + 1; v < cellStart_[c + 1]; ++v) consider(i, cellItems_[v]);
                    for (const auto& st : kStencil) {
                        const int nx = cx + st[0], ny = cy + st[1];
                        if (nx < 0 || nx >= ncx || ny < 0 || ny >= ncy) continue;
                        const int d = nx * ncy + ny;
                        for (int v = cellStart_[d]; v < cellStart_[d + 1]; ++v) consider(i, cellItems_[v]);
                    }
                }
            }
    }
}

void ParticleSystem::sortCandidates() {
    const ParticleStore& s = store_;
    const int n = s.size();
    // order the candidates by key without a comparison sort: bucket by the rank of the lower
    // particle in id order, then sort each (short) bucket by the higher id
    {
        idOrder_.resize(static_cast<std::size_t>(n));
        std::iota(idOrder_.begin(), idOrder_.end(), 0);
        std::sort(idOrder_.begin(), idOrder_.end(), [&](int u, int v) { return s.id[u] < s.id[v]; });
        idRank_.resize(static_cast<std::size_t>(n));
        for (int k = 0; k < n; ++k) idRank_[idOrder_[k]] = k;
        bucket_.assign(static_cast<std::size_t>(n) + 1, 0);
        for (const Pair& q : scratch_) ++bucket_[idRank_[q.a] + 1];
        std::partial_sum(bucket_.begin(), bucket_.end(), bucket_.begin());
        sorted_.resize(scratch_.size());
        std::vector<int>& fill = cellOf_; // reuse as the fill pointers
        fill.assign(bucket_.begin(), bucket_.end() - 1);
        for (const Pair& q : scratch_) sorted_[fill[idRank_[q.a]]++] = q;
        for (int k = 0; k < n; ++k) // insertion sort: a handful of partners each
            for (int u = bucket_[k] + 1; u < bucket_[k + 1]; ++u)
                for (int v = u; v > bucket_[k] && sorted_[v].hi < sorted_[v - 1].hi; --v)
                    std::swap(sorted_[v], sorted_[v - 1]);
        scratch_.swap(sorted_);
    }
}

void ParticleSystem::carryHistory() {
    const ParticleStore& s = store_;
    const int n = s.size();
    // carry the history of the existing records (both lists sorted by key); records received in a
    // migration were appended unsorted
    {
        const auto tail = std::is_sorted_until(pairs_.begin(), pairs_.end(), keyLess);
        if (tail != pairs_.end()) {
            std::sort(tail, pairs_.end(), keyLess);
            std::inplace_merge(pairs_.begin(), tail, pairs_.end(), keyLess);
        }
    }
    // intact bonds stretched beyond r_i + r_j + skin are not candidates: add them from their records
    {
        std::vector<Pair> missing;
        std::size_t c = 0;
        for (const Pair& q : pairs_) {
            if (!q.bonded) continue;
            while (c < scratch_.size() && keyLess(scratch_[c], q)) ++c;
            if (c < scratch_.size() && scratch_[c].lo == q.lo && scratch_[c].hi == q.hi) continue;
            missing.push_back(q);
        }
        if (!missing.empty()) {
            std::vector<std::pair<std::int64_t, int>> index(static_cast<std::size_t>(n));
            for (int i = 0; i < n; ++i) index[static_cast<std::size_t>(i)] = {s.id[i], i};
            std::sort(index.begin(), index.end());
            auto find = [&](std::int64_t gid) {
                auto it = std::lower_bound(index.begin(), index.end(), std::make_pair(gid, -1));
                return it != index.end() && it->first == gid ? it->second : -1;
            };
            for (Pair q : missing) {
                q.a = find(q.lo);
                q.b = find(q.hi);
                if (q.a < 0 || q.b < 0) continue; // reported as a lost bond below
                scratch_.push_back(q);
            }
            std::sort(scratch_.begin(), scratch_.end(), keyLess);
        }
    }
    std::size_t k = 0;
    for (Pair& p : scratch_) {
        while (k < pairs_.size() && keyLess(pairs_[k], p)) {
            if (pairs_[k].bonded)
                throw std::runtime_error(
                    "intact bond " + std::to_string(pairs_[k].bondId) + " between particles " +
                    std::to_string(pairs_[k].lo) + " and " + std::to_string(pairs_[k].hi) +
                    " lost its partner at a neighbour build on rank " + std::to_string(rank_));
            ++k;
        }
        if (k < pairs_.size() && pairs_[k].lo == p.lo && pairs_[k].hi == p.hi) {
            const Pair& o = pairs_[k];
            p.h = o.h;
            p.d0 = o.d0;
            p.bondId = o.bondId;
            p.bonded = o.bonded;
            p.tension = o.tension;
            p.shear = o.shear;
            ++k;
        }
    }
    for (; k < pairs_.size(); ++k)
        if (pairs_[k].bonded)
            throw std::runtime_error(
                "intact bond " + std::to_string(pairs_[k].bondId) + " between particles " +
                std::to_string(pairs_[k].lo) + " and " + std::to_string(pairs_[k].hi) +
                " lost its partner at a neighbour build on rank " + std::to_string(rank_));
    pairs_.swap(scratch_);
}

void ParticleSystem::assignReverseSlots() {
    const ParticleStore& s = store_;
    const int owned = s.owned();
    // slots that belong to ghosts go to their owners
    outgoing_.clear();
    outgoingRanks_.clear();
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
        const Pair& q = pairs_[p];
        for (int side = 0; side < 2; ++side) {
            const int li = side == 0 ? q.a : q.b;
            if (li < owned) continue;
            const int owner = s.rank[li];
            auto it = std::find(outgoingRanks_.begin(), outgoingRanks_.end(), owner);
            if (it == outgoingRanks_.end()) {
                outgoingRanks_.push_back(owner);
                outgoing_.emplace_back();
                it = outgoingRanks_.end() - 1;
            }
            outgoing_[static_cast<std::size_t>(it - outgoingRanks_.begin())].push_back(
                {static_cast<int>(2 * p + side), side == 0 ? q.lo : q.hi, side == 0 ? q.hi : q.lo});
        }
    }
    // order the outgoing lists by destination rank so both sides agree on the message order
    std::vector<std::size_t> order(outgoingRanks_.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](std::size_t u, std::size_t v) { return outgoingRanks_[u] < outgoingRanks_[v]; });
    std::vector<std::vector<OutgoingSlot>> o2;
    std::vector<int> r2;
    for (auto u : order) {
        o2.push_back(std::move(outgoing_[u]));
        r2.push_back(outgoingRanks_[u]);
    }
    outgoing_.swap(o2);
    outgoingRanks_.swap(r2);
}

void ParticleSystem::setIncoming(const std::vector<std::pair<std::int64_t, std::int64_t>>& remote) {
    const ParticleStore& s = store_;
    const int owned = s.owned();
    const std::size_t local = 2 * pairs_.size();
    contrib_.assign(3 * (local + remote.size()), 0.0);
    // gid -> owned index (owned particles are few per rank; a sorted index is enough)
    std::vector<std::pair<std::int64_t, int>> index(static_cast<std::size_t>(owned));
    for (int i = 0; i < owned; ++i) index[i] = {s.id[i], i};
    std::sort(index.begin(), index.end());
    auto lookup = [&](std::int64_t gid) {
        auto it = std::lower_bound(index.begin(), index.end(), std::make_pair(gid, -1));
        if (it == index.end() || it->first != gid)
            throw std::runtime_error("rank " + std::to_string(rank_) + " received a reaction for particle " +
                                     std::to_string(gid) + ", which it does not own");
        return it->second;
    };
    struct Entry {
        int particle;
        std::int64_t partner;
        int slot;
    };
    std::vector<Entry> entries;
    entries.reserve(local + remote.size());
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
        const Pair& q = pairs_[p];
        if (q.a < owned) entries.push_back({q.a, q.hi, static_cast<int>(2 * p)});
        if (q.b < owned) entries.push_back({q.b, q.lo, static_cast<int>(2 * p + 1)});
    }
    for (std::size_t k = 0; k < remote.size(); ++k)
        entries.push_back({lookup(remote[k].first), remote[k].second, static_cast<int>(local + k)});
    // counting sort by particle, then insertion sort of each particle's few partners by id
    sumStart_.assign(static_cast<std::size_t>(owned) + 1, 0);
    for (const Entry& e : entries) ++sumStart_[e.particle + 1];
    std::partial_sum(sumStart_.begin(), sumStart_.end(), sumStart_.begin());
    std::vector<int> fill(sumStart_.begin(), sumStart_.end() - 1);
    std::vector<std::int64_t> partner(entries.size());
    sumSlot_.resize(entries.size());
    for (const Entry& e : entries) {
        const int at = fill[e.particle]++;
        sumSlot_[at] = e.slot;
        partner[at] = e.partner;
    }
    for (int i = 0; i < owned; ++i)
        for (int u = sumStart_[i] + 1; u < sumStart_[i + 1]; ++u)
            for (int v = u; v > sumStart_[i] && partner[v] < partner[v - 1]; --v) {
                std::swap(partner[v], partner[v - 1]);
                std::swap(sumSlot_[v], sumSlot_[v - 1]);
            }
}

// ---------------------------------------------------------------------------------------------
void ParticleSystem::kickDrift(double dt) {
    ParticleStore& s = store_;
    const int owned = s.owned();
    const double h = 0.5 * dt;
    for (int i = 0; i < owned; ++i) {
        switch (s.motion[i]) {
        case Motion::Free:
            s.vx[i] += h * s.fx[i] * s.invM[i];
            s.vy[i] += h * s.fy[i] * s.invM[i];
            s.w[i] += h * s.t[i] * s.invI[i];
            break;
        case Motion::Driven:
            s.vx[i] = s.dvx[i];
            s.vy[i] = s.dvy[i];
            s.w[i] = s.dw[i];
            break;
        case Motion::Fixed:
            continue;
        }
        s.x[i] += dt * s.vx[i];
        s.y[i] += dt * s.vy[i];
    }
}

double ParticleSystem::maxDisplacementSq() const {
    const ParticleStore& s = store_;
    double m = 0.0;
    for (int i = 0; i < s.owned(); ++i) {
        const double dx = s.x[i] - s.x0[i], dy = s.y[i] - s.y0[i];
        m = std::max(m, dx * dx + dy * dy);
    }
    return m;
}

template <class Tangential, bool Bonds> void ParticleSystem::pairKernel(double time) {
    const ParticleStore& s = store_;
    const LawParams& law = laws_;
    double* __restrict cf = contrib_.data();
    const std::size_t np = pairs_.size();
    for (std::size_t p = 0; p < np; ++p) {
        Pair& q = pairs_[p];
        const int i = q.a, j = q.b;
        double* c = cf + 6 * p;
        const double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i];
        const double d2 = dx * dx + dy * dy;
        const double rs = s.r[i] + s.r[j];
        if ((!Bonds || !q.bonded) && d2 >= rs * rs) {
            if (q.h.xi != 0.0 || q.h.theta != 0.0) q.h = PairHistory{};
            c[0] = c[1] = c[2] = c[3] = c[4] = c[5] = 0.0;
            continue;
        }
        const double d = std::sqrt(d2);
        const double nx = dx / d, ny = dy / d;
        const double tx = -ny, ty = nx;
        const double dvx = s.vx[j] - s.vx[i], dvy = s.vy[j] - s.vy[i];
        double invSum = s.invM[i] + s.invM[j];
        if (invSum == 0.0) invSum = 1.0 / s.m[i] + 1.0 / s.m[j];
        ContactKinematics k;
        k.delta = rs - d;
        k.deltaDot = -(dvx * nx + dvy * ny);
        // lever arms to the contact point in the middle of the gap (or overlap): objective, so a
        // rigidly rotating bonded pair accumulates no shear
        const double li = 0.5 * (d + s.r[i] - s.r[j]), lj = d - li;
        k.vt = dvx * tx + dvy * ty - s.w[j] * lj - s.w[i] * li;
        {
            // the spring increments use the geometry at the half step, where the velocities live:
            // second order, so undamped springs conserve energy without drift
            const double h = 0.5 * law.dt;
            const double mx = dx - h * dvx, my = dy - h * dvy;
            const double dm = std::sqrt(mx * mx + my * my);
            const double lim = 0.5 * (dm + s.r[i] - s.r[j]);
            k.vtHalf = (dvx * -my + dvy * mx) / dm - s.w[j] * (dm - lim) - s.w[i] * lim;
        }
        k.wRel = s.w[i] - s.w[j];
        k.rEff = s.r[i] * s.r[j] / rs;
        k.mEff = 1.0 / invSum;
        k.mTan = k.mEff / 3.0; // discs: r^2 / I = 2 / m on each side
        FrameForce f;
        bool contact = true;
        if constexpr (Bonds) {
            if (q.bonded) {
                BondElastic el{};
                if (bondForce(law, k, d - q.d0, q.h, f, el)) {
                    contact = false;
                    q.tension = el.tension;
                    q.shear = el.shear;
                } else {
                    broken_.push_back({q.bondId, q.lo, q.hi, el.tension, el.shear, time});
                    q.bonded = 0;
                    q.tension = el.tension;
                    q.shear = el.shear;
                    q.h = PairHistory{};
                }
            }
        }
        if (contact) f = contactForce<Tangential>(law, k, q.h);
        const double fx = -f.fn * nx + f.fs * tx, fy = -f.fn * ny + f.fs * ty;
        c[0] = fx;
        c[1] = fy;
        c[2] = li * f.fs + f.mr;
        c[3] = -fx;
        c[4] = -fy;
        c[5] = lj * f.fs - f.mr;
    }
}

void ParticleSystem::computePairForces(double time) {
    const bool bonds = laws_.bonds();
    TangentialLaws::with(laws_.tangential, [&]<class Tangential>() {
        if (bonds)
            pairKernel<Tangential, true>(time);
        else
            pairKernel<Tangential, false>(time);
    });
}

void ParticleSystem::wallForce(int i, int wall, double& fx, double& fy, double& tq) {
    ParticleStore& s = store_;
    // unit normal from the particle towards the wall, and the centre-to-wall distance
    double nx = 0, ny = 0, dist = 0;
    switch (wall) {
    case 0:
        nx = -1;
        dist = s.x[i] - walls_.xmin;
        break;
    case 1:
        nx = 1;
        dist = walls_.xmax - s.x[i];
        break;
    case 2:
        ny = -1;
        dist = s.y[i] - walls_.ymin;
        break;
    default:
        ny = 1;
        dist = walls_.ymax - s.y[i];
        break;
    }
    PairHistory& h = s.wallHistory[static_cast<std::size_t>(i) * kWalls + wall];
    if (dist >= s.r[i]) {
        h = PairHistory{};
        return;
    }
    const double tx = -ny, ty = nx;
    ContactKinematics k;
    k.delta = s.r[i] - dist;
    k.deltaDot = s.vx[i] * nx + s.vy[i] * ny;
    k.vt = -(s.vx[i] * tx + s.vy[i] * ty) - s.w[i] * dist;
    k.vtHalf = k.vt; // a plane wall does not turn: no frame rotation to correct
    k.wRel = s.w[i];
    k.rEff = s.r[i];
    k.mEff = s.m[i];
    k.mTan = s.m[i] / 3.0;
    FrameForce f;
    TangentialLaws::with(laws_.tangential,
                         [&]<class Tangential>() { f = contactForce<Tangential>(laws_, k, h); });
    fx += -f.fn * nx + f.fs * tx;
    fy += -f.fn * ny + f.fs * ty;
    tq += dist * f.fs + f.mr;
}

void ParticleSystem::sumForces() {
    ParticleStore& s = store_;
    const int owned = s.owned();
    const double* cf = contrib_.data();
    const bool anyWall = walls_.on[0] || walls_.on[1] || walls_.on[2] || walls_.on[3];
    for (int i = 0; i < owned; ++i) {
        double fx = 0.0, fy = 0.0, tq = 0.0;
        for (int e = sumStart_[i]; e < sumStart_[i + 1]; ++e) {
            const double* c = cf + 3 * sumSlot_[e];
            fx += c[0];
            fy += c[1];
            tq += c[2];
        }
        if (anyWall && s.motion[i] == Motion::Free) {
            // most grains touch no wall: test the four distances first, call the law only on contact
            const double gap[kWalls] = {s.x[i] - walls_.xmin, walls_.xmax - s.x[i], s.y[i] - walls_.ymin,
                                        walls_.ymax - s.y[i]};
            for (int wl = 0; wl < kWalls; ++wl) {
                if (!walls_.on[wl]) continue;
                if (gap[wl] < s.r[i]) {
                    wallForce(i, wl, fx, fy, tq);
                } else {
                    PairHistory& h = s.wallHistory[static_cast<std::size_t>(i) * kWalls + wl];
                    if (h.xi != 0.0 || h.theta != 0.0) h = PairHistory{};
                }
            }
        }
        s.fx[i] = fx + s.m[i] * gravity_[0] + s.hx[i];
        s.fy[i] = fy + s.m[i] * gravity_[1] + s.hy[i];
        s.t[i] = tq + s.ht[i];
    }
}

void ParticleSystem::kick(double dt) {
    ParticleStore& s = store_;
    const int owned = s.owned();
    const double h = 0.5 * dt;
    for (int i = 0; i < owned; ++i) {
        if (s.motion[i] != Motion::Free) continue;
        s.vx[i] += h * s.fx[i] * s.invM[i];
        s.vy[i] += h * s.fy[i] * s.invM[i];
        s.w[i] += h * s.t[i] * s.invI[i];
        if (s.kineticEnergy(i) > erosionThreshold_) s.eroded[i] = 1;
    }
}

// ---------------------------------------------------------------------------------------------
std::vector<std::pair<std::int64_t, std::int64_t>> ParticleSystem::bondCandidates() const {
    const ParticleStore& s = store_;
    std::vector<std::pair<std::int64_t, std::int64_t>> keys;
    for (const Pair& q : pairs_) {
        const double d = std::hypot(s.x[q.b] - s.x[q.a], s.y[q.b] - s.y[q.a]);
        if (d - s.r[q.a] - s.r[q.b] < laws_.bondGap) keys.emplace_back(q.lo, q.hi);
    }
    return keys;
}

int ParticleSystem::createBonds(const std::vector<std::pair<std::int64_t, std::int64_t>>& sortedKeys) {
    const ParticleStore& s = store_;
    int made = 0;
    for (Pair& q : pairs_) {
        auto it = std::lower_bound(sortedKeys.begin(), sortedKeys.end(), std::make_pair(q.lo, q.hi));
        if (it == sortedKeys.end() || it->first != q.lo || it->second != q.hi) continue;
        q.bonded = 1;
        q.bondId = static_cast<std::int32_t>(it - sortedKeys.begin());
        q.d0 = std::hypot(s.x[q.b] - s.x[q.a], s.y[q.b] - s.y[q.a]);
        q.h = PairHistory{};
        ++made;
    }
    return made;
}

int ParticleSystem::intactBonds() const {
    int n = 0;
    for (const Pair& q : pairs_) n += q.bonded;
    return n;
}

double ParticleSystem::kineticEnergy() const {
    double e = 0.0;
    for (int i = 0; i < store_.owned(); ++i) e += store_.kineticEnergy(i);
    return e;
}

double ParticleSystem::elasticEnergy() const {
    const ParticleStore& s = store_;
    double e = 0.0;
    auto spring = [](double k, double u) { return 0.5 * k * u * u; };
    for (const Pair& q : pairs_) {
        const double d = std::hypot(s.x[q.b] - s.x[q.a], s.y[q.b] - s.y[q.a]);
        const double delta = s.r[q.a] + s.r[q.b] - d;
        const double rEff = s.r[q.a] * s.r[q.b] / (s.r[q.a] + s.r[q.b]);
        if (delta > 0.0) e += spring(laws_.kn, delta);
        if (q.bonded)
            e += spring(laws_.knb, d - q.d0) + spring(laws_.ksb, q.h.xi);
        else
            TangentialLaws::with(laws_.tangential,
                                 [&]<class Tangential>() { e += Tangential::energy(laws_, q.h.xi); });
        e += spring(laws_.kRollRatio * laws_.kn * rEff * rEff, q.h.theta);
    }
    for (int i = 0; i < s.owned(); ++i)
        for (int wl = 0; wl < kWalls; ++wl) {
            if (!walls_.on[wl]) continue;
            const double dist = wl == 0   ? s.x[i] - walls_.xmin
                                : wl == 1 ? walls_.xmax - s.x[i]
                                : wl == 2 ? s.y[i] - walls_.ymin
                                          : walls_.ymax - s.y[i];
            const PairHistory& h = s.wallHistory[static_cast<std::size_t>(i) * kWalls + wl];
            if (dist < s.r[i]) e += spring(laws_.kn, s.r[i] - dist) + spring(laws_.ks, h.xi);
            e += spring(laws_.kRollRatio * laws_.kn * s.r[i] * s.r[i], h.theta);
        }
    return e;
}

double ParticleSystem::maxRelativeOverlap(int* which) const {
    const ParticleStore& s = store_;
    double m = 0.0;
    if (which) *which = -1;
    for (std::size_t k = 0; k < pairs_.size(); ++k) {
        const Pair& q = pairs_[k];
        const double d = std::hypot(s.x[q.b] - s.x[q.a], s.y[q.b] - s.y[q.a]);
        const double o = (s.r[q.a] + s.r[q.b] - d) / std::min(s.r[q.a], s.r[q.b]);
        if (o > m || !std::isfinite(o)) {
            m = o;
            if (which) *which = static_cast<int>(k);
            if (!std::isfinite(o)) break;
        }
    }
    return m;
}

void ParticleSystem::stepSerial(double dt, double time) {
    kickDrift(dt);
    if (maxDisplacementSq() > 0.25 * skin_ * skin_) {
        buildPairs();
        setIncoming({});
    }
    computePairForces(time);
    sumForces();
    kick(dt);
}

} // namespace lbdem::dem
