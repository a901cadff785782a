#include "decomposition/ParticleExchange.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace lbdem {

using dem::Pair;
using dem::ParticleStore;
using dem::ParticleSystem;

ParticleExchange::ParticleExchange(MPI_Comm comm, const StripLayout& layout, double dx, double ghostRange)
    : comm_(comm), ghostRange_(ghostRange) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &ranks_);
    left_ = rank_ > 0 ? rank_ - 1 : -1;
    right_ = rank_ + 1 < ranks_ ? rank_ + 1 : -1;
    for (int s : layout.starts()) edges_.push_back(s * dx);
}

int ParticleExchange::ownerOf(double x) const {
    // edges_ is increasing; the owner is the last strip whose left edge is <= x
    const auto it = std::upper_bound(edges_.begin() + 1, edges_.end() - 1, x);
    return static_cast<int>(it - (edges_.begin() + 1));
}

void ParticleExchange::swap(std::vector<double>& toLeft, std::vector<double>& toRight,
                            std::vector<double>& fromLeft, std::vector<double>& fromRight, bool knownSizes) {
    if (!knownSizes) {
        long nl = static_cast<long>(toLeft.size()), nr = static_cast<long>(toRight.size()), rl = 0, rr = 0;
        MPI_Request q[4];
        int k = 0;
        if (left_ >= 0) {
            MPI_Irecv(&rl, 1, MPI_LONG, left_, 11, comm_, &q[k++]);
            MPI_Isend(&nl, 1, MPI_LONG, left_, 12, comm_, &q[k++]);
        }
        if (right_ >= 0) {
            MPI_Irecv(&rr, 1, MPI_LONG, right_, 12, comm_, &q[k++]);
            MPI_Isend(&nr, 1, MPI_LONG, right_, 11, comm_, &q[k++]);
        }
        MPI_Waitall(k, q, MPI_STATUSES_IGNORE);
        fromLeft.resize(static_cast<std::size_t>(rl));
        fromRight.resize(static_cast<std::size_t>(rr));
    }
    MPI_Request q[4];
    int k = 0;
    if (left_ >= 0) {
        MPI_Irecv(fromLeft.data(), static_cast<int>(fromLeft.size()), MPI_DOUBLE, left_, 21, comm_, &q[k++]);
        MPI_Isend(toLeft.data(), static_cast<int>(toLeft.size()), MPI_DOUBLE, left_, 22, comm_, &q[k++]);
    }
    if (right_ >= 0) {
        MPI_Irecv(fromRight.data(), static_cast<int>(fromRight.size()), MPI_DOUBLE, right_, 22, comm_,
                  &q[k++]);
        MPI_Isend(toRight.data(), static_cast<int>(toRight.size()), MPI_DOUBLE, right_, 21, comm_, &q[k++]);
    }
    MPI_Waitall(k, q, MPI_STATUSES_IGNORE);
}

void ParticleExchange::migrate(ParticleSystem& sys) {
    ParticleStore& s = sys.store();
    auto& pairs = sys.pairs();
    auto side = [&](int dest, const char* what, std::int64_t id) -> std::vector<double>& {
        if (dest == left_ && left_ >= 0) return bufTL_;
        if (dest == right_ && right_ >= 0) return bufTR_;
        throw std::runtime_error(
            std::string(what) + " " + std::to_string(id) + " on rank " + std::to_string(rank_) +
            " must move to rank " + std::to_string(dest) +
            ", which is not a neighbour: it moved more than a strip between two neighbour builds");
    };
    bufTL_.assign(1, 0.0);
    bufTR_.assign(1, 0.0);
    std::vector<std::uint8_t> gone(static_cast<std::size_t>(s.owned()), 0);
    for (int i = 0; i < s.owned(); ++i) {
        const int o = ownerOf(s.x[i]);
        if (o == rank_) continue;
        auto& b = side(o, "particle", s.id[i]);
        s.packMigrate(i, b);
        b[0] += 1.0;
        gone[static_cast<std::size_t>(i)] = 1;
    }
    // pair records follow min(owner of lo, owner of hi); positions of ghosts are current
    const std::size_t markL = bufTL_.size(), markR = bufTR_.size();
    bufTL_.push_back(0.0);
    bufTR_.push_back(0.0);
    std::size_t keep = 0;
    for (std::size_t p = 0; p < pairs.size(); ++p) {
        const Pair& q = pairs[p];
        const int o = std::min(ownerOf(s.x[q.a]), ownerOf(s.x[q.b]));
        if (o == rank_) {
            pairs[keep++] = q;
            continue;
        }
        auto& b = side(o, "the record of pair with particle", q.lo);
        const double v[Pair::kPackDoubles] = {
            static_cast<double>(q.lo),     static_cast<double>(q.hi),     q.h.xi,    q.h.theta, q.d0,
            static_cast<double>(q.bondId), static_cast<double>(q.bonded), q.tension, q.shear};
        b.insert(b.end(), v, v + Pair::kPackDoubles);
        b[&b == &bufTL_ ? markL : markR] += 1.0;
    }
    pairs.resize(keep);
    s.clearGhosts();
    s.removeOwned(gone);
    swap(bufTL_, bufTR_, bufFL_, bufFR_, false);
    for (auto* in : {&bufFL_, &bufFR_}) {
        if (in->empty()) continue;
        const double* d = in->data();
        const int np = static_cast<int>(*d++);
        for (int k = 0; k < np; ++k, d += ParticleStore::kMigrateDoubles) s.unpackMigrate(d);
        const int nr = static_cast<int>(*d++);
        for (int k = 0; k < nr; ++k, d += Pair::kPackDoubles) {
            Pair q;
            q.lo = static_cast<std::int64_t>(d[0]);
            q.hi = static_cast<std::int64_t>(d[1]);
            q.h = {d[2], d[3]};
            q.d0 = d[4];
            q.bondId = static_cast<std::int32_t>(d[5]);
            q.bonded = static_cast<std::uint8_t>(d[6]);
            q.tension = d[7];
            q.shear = d[8];
            pairs.push_back(q);
        }
    }
}

void ParticleExchange::borders(ParticleSystem& sys) {
    ParticleStore& s = sys.store();
    s.clearGhosts();
    sendLeft_.clear();
    sendRight_.clear();
    bufTL_.clear();
    bufTR_.clear();
    const double xl = edges_[static_cast<std::size_t>(rank_)] + ghostRange_;
    const double xr = edges_[static_cast<std::size_t>(rank_) + 1] - ghostRange_;
    for (int i = 0; i < s.owned(); ++i) {
        if (left_ >= 0 && s.x[i] < xl) {
            sendLeft_.push_back(i);
            s.packGhost(i, bufTL_);
        }
        if (right_ >= 0 && s.x[i] > xr) {
            sendRight_.push_back(i);
            s.packGhost(i, bufTR_);
        }
    }
    swap(bufTL_, bufTR_, bufFL_, bufFR_, false);
    ghostsFromLeft_ = static_cast<int>(bufFL_.size()) / ParticleStore::kGhostDoubles;
    ghostsFromRight_ = static_cast<int>(bufFR_.size()) / ParticleStore::kGhostDoubles;
    for (int k = 0; k < ghostsFromLeft_; ++k)
        s.unpackGhost(bufFL_.data() + k * ParticleStore::kGhostDoubles, left_);
    for (int k = 0; k < ghostsFromRight_; ++k)
        s.unpackGhost(bufFR_.data() + k * ParticleStore::kGhostDoubles, right_);
}

void ParticleExchange::forward(ParticleSystem& sys) {
    if (ranks_ == 1) return;
    ParticleStore& s = sys.store();
    constexpr int w = ParticleStore::kForwardDoubles;
    bufTL_.resize(sendLeft_.size() * w);
    bufTR_.resize(sendRight_.size() * w);
    for (std::size_t k = 0; k < sendLeft_.size(); ++k) s.packForward(sendLeft_[k], bufTL_.data() + k * w);
    for (std::size_t k = 0; k < sendRight_.size(); ++k) s.packForward(sendRight_[k], bufTR_.data() + k * w);
    bufFL_.resize(static_cast<std::size_t>(ghostsFromLeft_) * w);
    bufFR_.resize(static_cast<std::size_t>(ghostsFromRight_) * w);
    swap(bufTL_, bufTR_, bufFL_, bufFR_, true);
    const int g0 = s.owned();
    for (int k = 0; k < ghostsFromLeft_; ++k) s.unpackForward(g0 + k, bufFL_.data() + k * w);
    for (int k = 0; k < ghostsFromRight_; ++k)
        s.unpackForward(g0 + ghostsFromLeft_ + k, bufFR_.data() + k * w);
}

void ParticleExchange::announceReactions(ParticleSystem& sys) {
    bufTL_.clear();
    bufTR_.clear();
    for (std::size_t k = 0; k < sys.outgoing().size(); ++k) {
        const int dest = sys.outgoingRank(k);
        std::vector<double>* b = dest == left_ ? &bufTL_ : dest == right_ ? &bufTR_ : nullptr;
        if (!b || dest < 0)
            throw std::runtime_error("rank " + std::to_string(rank_) +
                                     " computes a pair with a ghost of rank " + std::to_string(dest) +
                                     ", which is not a neighbour");
        for (const auto& o : sys.outgoing()[k]) {
            b->push_back(static_cast<double>(o.ghost));
            b->push_back(static_cast<double>(o.partner));
        }
    }
    swap(bufTL_, bufTR_, bufFL_, bufFR_, false);
    std::vector<std::pair<std::int64_t, std::int64_t>> remote;
    for (auto* in : {&bufFL_, &bufFR_})
        for (std::size_t k = 0; k + 1 < in->size(); k += 2)
            remote.emplace_back(static_cast<std::int64_t>((*in)[k]), static_cast<std::int64_t>((*in)[k + 1]));
    reactionsFromLeft_ = static_cast<int>(bufFL_.size() / 2);
    reactionsFromRight_ = static_cast<int>(bufFR_.size() / 2);
    sys.setIncoming(remote);
}

void ParticleExchange::reverse(ParticleSystem& sys) {
    if (ranks_ == 1) return;
    bufTL_.clear();
    bufTR_.clear();
    for (std::size_t k = 0; k < sys.outgoing().size(); ++k) {
        std::vector<double>& b = sys.outgoingRank(k) == left_ ? bufTL_ : bufTR_;
        for (const auto& o : sys.outgoing()[k]) {
            const double* c = sys.contribution(o.slot);
            b.insert(b.end(), c, c + 3);
        }
    }
    bufFL_.resize(static_cast<std::size_t>(reactionsFromLeft_) * 3);
    bufFR_.resize(static_cast<std::size_t>(reactionsFromRight_) * 3);
    swap(bufTL_, bufTR_, bufFL_, bufFR_, true);
    double* dst = sys.incomingContributions();
    std::copy(bufFL_.begin(), bufFL_.end(), dst);
    std::copy(bufFR_.begin(), bufFR_.end(), dst + bufFL_.size());
}

std::vector<std::pair<std::int64_t, std::int64_t>>
ParticleExchange::allKeys(const std::vector<std::pair<std::int64_t, std::int64_t>>& local) const {
    std::vector<long long> mine;
    for (const auto& k : local) {
        mine.push_back(k.first);
        mine.push_back(k.second);
    }
    int n = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(ranks_)), displs(static_cast<std::size_t>(ranks_), 0);
    MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_);
    for (int r = 1; r < ranks_; ++r) displs[r] = displs[r - 1] + counts[r - 1];
    std::vector<long long> all(static_cast<std::size_t>(displs.back() + counts.back()));
    MPI_Allgatherv(mine.data(), n, MPI_LONG_LONG, all.data(), counts.data(), displs.data(), MPI_LONG_LONG,
                   comm_);
    std::vector<std::pair<std::int64_t, std::int64_t>> keys;
    for (std::size_t k = 0; k + 1 < all.size(); k += 2) keys.emplace_back(all[k], all[k + 1]);
    std::sort(keys.begin(), keys.end());
    return keys;
}

void ParticleExchange::reduceHydro(ParticleSystem& sys, const std::vector<dem::PartialLoad>& partials,
                                   double forceScale, double torqueScale) {
    ParticleStore& s = sys.store();
    const int owned = s.owned();
    for (int i = 0; i < owned; ++i) s.hx[i] = s.hy[i] = s.ht[i] = 0.0;
    bufTL_.clear();
    bufTR_.clear();
    auto pack = [](std::vector<double>& b, const dem::PartialLoad& p) {
        const double v[5] = {static_cast<double>(p.particle), static_cast<double>(p.column), p.fx, p.fy, p.t};
        b.insert(b.end(), v, v + 5);
    };
    auto add = [&](int i, double fx, double fy, double t) {
        s.hx[i] += fx;
        s.hy[i] += fy;
        s.ht[i] += t;
    };
    auto checked = [&](const dem::PartialLoad& p) {
        if (p.local < 0 || p.local >= s.size() || s.id[p.local] != p.particle)
            throw std::runtime_error("hydrodynamic load for particle " + std::to_string(p.particle) +
                                     ", unknown on rank " + std::to_string(rank_));
        return p.local;
    };
    for (const auto& p : partials) {
        if (p.particle < 0) continue;  // a fixed ring of the lattice, not a particle
        const int i = checked(p);
        if (i >= owned) pack(s.rank[i] == left_ ? bufTL_ : bufTR_, p);
    }
    swap(bufTL_, bufTR_, bufFL_, bufFR_, false);
    // the owned particles by id, for the loads that arrive (only when some do)
    std::vector<std::pair<std::int64_t, int>>& index = idIndex_;  // kept: no allocation per step
    if (!bufFL_.empty() || !bufFR_.empty()) {
        index.resize(static_cast<std::size_t>(owned));
        for (int i = 0; i < owned; ++i) index[static_cast<std::size_t>(i)] = {s.id[i], i};
        std::sort(index.begin(), index.end());
    }
    // column order: the left neighbour's columns, ours, the right neighbour's
    auto addBuffer = [&](const std::vector<double>& b) {
        for (std::size_t k = 0; k + 4 < b.size(); k += 5) {
            const auto gid = static_cast<std::int64_t>(b[k]);
            auto it = std::lower_bound(index.begin(), index.end(), std::make_pair(gid, -1));
            if (it == index.end() || it->first != gid)
                throw std::runtime_error("rank " + std::to_string(rank_) + " received the load of particle " +
                                         std::to_string(gid) + ", which it does not own");
            add(it->second, b[k + 2], b[k + 3], b[k + 4]);
        }
    };
    addBuffer(bufFL_);
    for (const auto& p : partials) {
        if (p.particle < 0) continue;
        const int i = p.local;
        if (i < owned) add(i, p.fx, p.fy, p.t);
    }
    addBuffer(bufFR_);
    for (int i = 0; i < owned; ++i) {
        s.hx[i] *= forceScale;
        s.hy[i] *= forceScale;
        s.ht[i] *= torqueScale;
    }
}

} // namespace lbdem
