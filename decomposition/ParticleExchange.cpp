#include "lbdem/decomposition/ParticleExchange.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace lbdem {

using dem::Pair;
using dem::ParticleStore;
using dem::ParticleSystem;

ParticleExchange::ParticleExchange(MPI_Comm comm, ParticleDomain domain, double ghostRange, double skin)
    : comm_(comm), domain_(std::move(domain)), ghostRange_(ghostRange) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &ranks_);
    peers_ = domain_.peers(rank_, ghostRange + skin);
    peerOf_.assign(static_cast<std::size_t>(ranks_), -1);
    for (std::size_t k = 0; k < peers_.size(); ++k)
        peerOf_[static_cast<std::size_t>(peers_[k])] = static_cast<int>(k);
    const std::size_t n = peers_.size();
    sendLists_.resize(n);
    ghostsFrom_.assign(n, 0);
    reactionsFrom_.assign(n, 0);
    to_.resize(n);
    from_.resize(n);
    marks_.resize(n);
    sendSizes_.resize(n);
    recvSizes_.resize(n);
    requests_.resize(2 * n);
}

std::size_t ParticleExchange::peerOf(int rank, const char* what, std::int64_t id) const {
    const int k = rank >= 0 && rank < ranks_ ? peerOf_[static_cast<std::size_t>(rank)] : -1;
    if (k < 0)
        throw std::runtime_error(
            std::string(what) + " " + std::to_string(id) + " on rank " + std::to_string(rank_) +
            " must go to rank " + std::to_string(rank) +
            ", which is not a peer: it moved further than the skin between two neighbour builds");
    return static_cast<std::size_t>(k);
}

void ParticleExchange::swap(bool knownSizes) {
    const int n = static_cast<int>(peers_.size());
    MPI_Request* q = requests_.data();
    if (!knownSizes) {
        for (int k = 0; k < n; ++k) {
            sendSizes_[k] = static_cast<long>(to_[k].size());
            MPI_Irecv(&recvSizes_[k], 1, MPI_LONG, peers_[k], 11, comm_, &q[2 * k]);
            MPI_Isend(&sendSizes_[k], 1, MPI_LONG, peers_[k], 11, comm_, &q[2 * k + 1]);
        }
        MPI_Waitall(2 * n, q, MPI_STATUSES_IGNORE);
        for (int k = 0; k < n; ++k) from_[k].resize(static_cast<std::size_t>(recvSizes_[k]));
    }
    for (int k = 0; k < n; ++k) {
        MPI_Irecv(from_[k].data(), static_cast<int>(from_[k].size()), MPI_DOUBLE, peers_[k], 21, comm_,
                  &q[2 * k]);
        MPI_Isend(to_[k].data(), static_cast<int>(to_[k].size()), MPI_DOUBLE, peers_[k], 21, comm_,
                  &q[2 * k + 1]);
    }
    MPI_Waitall(2 * n, q, MPI_STATUSES_IGNORE);
}

void ParticleExchange::migrate(ParticleSystem& sys) {
    ParticleStore& s = sys.store();
    auto& pairs = sys.pairs();
    for (auto& b : to_) b.assign(1, 0.0);
    std::vector<std::uint8_t> gone(static_cast<std::size_t>(s.owned()), 0);
    for (int i = 0; i < s.owned(); ++i) {
        const int o = ownerOf(s.x[i], s.y[i]);
        if (o == rank_) continue;
        auto& b = to_[peerOf(o, "particle", s.id[i])];
        s.packMigrate(i, b);
        b[0] += 1.0;
        gone[static_cast<std::size_t>(i)] = 1;
    }
    // pair records follow min(owner of lo, owner of hi); positions of ghosts are current
    for (std::size_t k = 0; k < to_.size(); ++k) {
        marks_[k] = to_[k].size();
        to_[k].push_back(0.0);
    }
    std::size_t keep = 0;
    for (std::size_t p = 0; p < pairs.size(); ++p) {
        const Pair& q = pairs[p];
        const int o = std::min(ownerOf(s.x[q.a], s.y[q.a]), ownerOf(s.x[q.b], s.y[q.b]));
        if (o == rank_) {
            pairs[keep++] = q;
            continue;
        }
        const std::size_t k = peerOf(o, "the record of pair with particle", q.lo);
        auto& b = to_[k];
        const double v[Pair::kPackDoubles] = {
            static_cast<double>(q.lo),     static_cast<double>(q.hi),     q.h.xi,    q.h.theta, q.d0,
            static_cast<double>(q.bondId), static_cast<double>(q.bonded), q.tension, q.shear};
        b.insert(b.end(), v, v + Pair::kPackDoubles);
        b[marks_[k]] += 1.0;
    }
    pairs.resize(keep);
    s.clearGhosts();
    s.removeOwned(gone);
    swap(false);
    for (const auto& in : from_) {
        if (in.empty()) continue;
        const double* d = in.data();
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
    for (auto& l : sendLists_) l.clear();
    for (auto& b : to_) b.clear();
    for (int i = 0; i < s.owned(); ++i) {
        domain_.ranksNear(s.x[i], s.y[i], ghostRange_, rank_, near_);
        for (int r : near_) {
            const std::size_t k = peerOf(r, "the ghost of particle", s.id[i]);
            sendLists_[k].push_back(i);
            s.packGhost(i, to_[k]);
        }
    }
    swap(false);
    for (std::size_t k = 0; k < peers_.size(); ++k) {
        ghostsFrom_[k] = static_cast<int>(from_[k].size()) / ParticleStore::kGhostDoubles;
        for (int g = 0; g < ghostsFrom_[k]; ++g)
            s.unpackGhost(from_[k].data() + g * ParticleStore::kGhostDoubles, peers_[k]);
    }
}

void ParticleExchange::forward(ParticleSystem& sys) {
    if (peers_.empty()) return;
    ParticleStore& s = sys.store();
    constexpr int w = ParticleStore::kForwardDoubles;
    for (std::size_t k = 0; k < peers_.size(); ++k) {
        to_[k].resize(sendLists_[k].size() * w);
        for (std::size_t g = 0; g < sendLists_[k].size(); ++g)
            s.packForward(sendLists_[k][g], to_[k].data() + g * w);
        from_[k].resize(static_cast<std::size_t>(ghostsFrom_[k]) * w);
    }
    swap(true);
    int g0 = s.owned();
    for (std::size_t k = 0; k < peers_.size(); ++k)
        for (int g = 0; g < ghostsFrom_[k]; ++g) s.unpackForward(g0++, from_[k].data() + g * w);
}

void ParticleExchange::announceReactions(ParticleSystem& sys) {
    for (auto& b : to_) b.clear();
    for (std::size_t k = 0; k < sys.outgoing().size(); ++k) {
        const auto& out = sys.outgoing()[k];
        auto& b =
            to_[peerOf(sys.outgoingRank(k), "the reaction on ghost", out.empty() ? -1 : out.front().ghost)];
        for (const auto& o : sys.outgoing()[k]) {
            b.push_back(static_cast<double>(o.ghost));
            b.push_back(static_cast<double>(o.partner));
        }
    }
    swap(false);
    std::vector<std::pair<std::int64_t, std::int64_t>> remote;
    for (std::size_t k = 0; k < peers_.size(); ++k) {
        const auto& in = from_[k];
        for (std::size_t e = 0; e + 1 < in.size(); e += 2)
            remote.emplace_back(static_cast<std::int64_t>(in[e]), static_cast<std::int64_t>(in[e + 1]));
        reactionsFrom_[k] = static_cast<int>(in.size() / 2);
    }
    sys.setIncoming(remote);
}

void ParticleExchange::reverse(ParticleSystem& sys) {
    if (peers_.empty()) return;
    for (auto& b : to_) b.clear();
    for (std::size_t k = 0; k < sys.outgoing().size(); ++k) {
        auto& b = to_[static_cast<std::size_t>(peerOf_[static_cast<std::size_t>(sys.outgoingRank(k))])];
        for (const auto& o : sys.outgoing()[k]) {
            const double* c = sys.contribution(o.slot);
            b.insert(b.end(), c, c + 3);
        }
    }
    for (std::size_t k = 0; k < peers_.size(); ++k)
        from_[k].resize(static_cast<std::size_t>(reactionsFrom_[k]) * 3);
    swap(true);
    double* dst = sys.incomingContributions();
    for (const auto& in : from_) dst = std::copy(in.begin(), in.end(), dst);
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

void ParticleExchange::reduceHydro(ParticleSystem& sys, const std::vector<BlockLoads>& blocks,
                                   double forceScale, double torqueScale) {
    ParticleStore& s = sys.store();
    const int owned = s.owned();
    for (auto& b : to_) b.clear();
    pieces_.clear();
    // where each owned particle's partials come from: none (-1), one block of this rank and no
    // split column (its index: they come in column order, so they are added as they come), or
    // several places (-2: collected as pieces and put in column and row order)
    std::vector<int>& source = source_;
    source.assign(static_cast<std::size_t>(owned), -1);
    // ghosts' partials go to their owners as records: id, column, first row, terms, then
    // (fx, fy, t) or the terms
    for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
        const BlockLoads& b = blocks[bi];
        const std::vector<coupling::PartialLoad>& parts = *b.partials;
        for (std::size_t k = 0; k < parts.size(); ++k) {
            const coupling::PartialLoad& p = parts[k];
            if (p.particle < 0) continue; // a fixed ring
            if (p.local < 0 || p.local >= s.size() || s.id[p.local] != p.particle)
                throw std::runtime_error("hydrodynamic load for particle " + std::to_string(p.particle) +
                                         ", unknown on rank " + std::to_string(rank_));
            const bool split = (*b.split)[k] != 0;
            if (p.local < owned) {
                int& from = source[static_cast<std::size_t>(p.local)];
                from = split || (from != -1 && from != static_cast<int>(bi)) ? -2 : static_cast<int>(bi);
                continue;
            }
            const int n = split ? (*b.count)[k] : 0;
            const double* v = split ? &(*b.terms)[static_cast<std::size_t>((*b.first)[k])].fx : &p.fx;
            std::vector<double>& out =
                to_[peerOf(s.rank[p.local], "the hydrodynamic load of ghost", p.particle)];
            const double head[4] = {static_cast<double>(p.particle), static_cast<double>(p.column),
                                    static_cast<double>(b.row0), static_cast<double>(n)};
            out.insert(out.end(), head, head + 4);
            out.insert(out.end(), v, v + 3 * std::max(n, 1));
        }
    }
    swap(false);
    std::vector<std::pair<std::int64_t, int>>& index = idIndex_;
    if (std::any_of(from_.begin(), from_.end(), [](const auto& b) { return !b.empty(); })) {
        index.resize(static_cast<std::size_t>(owned));
        for (int i = 0; i < owned; ++i) index[static_cast<std::size_t>(i)] = {s.id[i], i};
        std::sort(index.begin(), index.end());
    }
    for (const auto& b : from_)
        for (std::size_t k = 0; k + 3 < b.size();) {
            const auto gid = static_cast<std::int64_t>(b[k]);
            const int n = static_cast<int>(b[k + 3]);
            auto it = std::lower_bound(index.begin(), index.end(), std::make_pair(gid, -1));
            if (it == index.end() || it->first != gid)
                throw std::runtime_error("rank " + std::to_string(rank_) + " received the load of particle " +
                                         std::to_string(gid) + ", which it does not own");
            source[static_cast<std::size_t>(it->second)] = -2;
            pieces_.push_back(
                {it->second, static_cast<int>(b[k + 1]), static_cast<int>(b[k + 2]), n, b.data() + k + 4});
            k += 4 + 3 * static_cast<std::size_t>(std::max(n, 1));
        }
    // one source: added in its (column) order; several: their pieces collected
    for (int i = 0; i < owned; ++i) s.hx[i] = s.hy[i] = s.ht[i] = 0.0;
    for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
        const BlockLoads& b = blocks[bi];
        const std::vector<coupling::PartialLoad>& parts = *b.partials;
        for (std::size_t k = 0; k < parts.size(); ++k) {
            const coupling::PartialLoad& p = parts[k];
            if (p.particle < 0 || p.local >= owned) continue;
            const int from = source[static_cast<std::size_t>(p.local)];
            if (from == static_cast<int>(bi)) {
                s.hx[p.local] += p.fx;
                s.hy[p.local] += p.fy;
                s.ht[p.local] += p.t;
            } else if (from == -2) {
                const bool split = (*b.split)[k] != 0;
                const int n = split ? (*b.count)[k] : 0;
                const double* v = split ? &(*b.terms)[static_cast<std::size_t>((*b.first)[k])].fx : &p.fx;
                pieces_.push_back({p.local, p.column, b.row0, n, v});
            }
        }
    }
    // the collected pieces by particle (a counting sort), then each particle's by column and row
    pieceStart_.assign(static_cast<std::size_t>(owned) + 1, 0);
    for (const Piece& p : pieces_) ++pieceStart_[static_cast<std::size_t>(p.local) + 1];
    for (std::size_t i = 1; i < pieceStart_.size(); ++i) pieceStart_[i] += pieceStart_[i - 1];
    sorted_.resize(pieces_.size());
    pieceFill_.assign(pieceStart_.begin(), pieceStart_.end() - 1);
    for (const Piece& p : pieces_)
        sorted_[static_cast<std::size_t>(pieceFill_[static_cast<std::size_t>(p.local)]++)] = p;
    for (int i = 0; i < owned; ++i) {
        if (source[static_cast<std::size_t>(i)] == -2) {
            const auto a = sorted_.begin() + pieceStart_[static_cast<std::size_t>(i)],
                       e = sorted_.begin() + pieceStart_[static_cast<std::size_t>(i) + 1];
            // insertion sort: a particle has a few pieces, often nearly in order
            for (auto k = a + (a != e ? 1 : 0); k < e; ++k)
                for (auto m = k; m != a && (m->column < (m - 1)->column ||
                                            (m->column == (m - 1)->column && m->row < (m - 1)->row));
                     --m)
                    std::iter_swap(m, m - 1);
            // columns in order; a cut column's pieces by row, its links' terms in order
            double hx = 0.0, hy = 0.0, ht = 0.0;
            for (auto k = a; k != e;) {
                double fx = 0.0, fy = 0.0, t = 0.0;
                auto c = k;
                for (; c != e && c->column == k->column; ++c)
                    for (int j = 0; j < std::max(c->terms, 1); ++j) {
                        fx += c->v[3 * j];
                        fy += c->v[3 * j + 1];
                        t += c->v[3 * j + 2];
                    }
                hx += fx;
                hy += fy;
                ht += t;
                k = c;
            }
            s.hx[i] = hx;
            s.hy[i] = hy;
            s.ht[i] = ht;
        }
        s.hx[i] *= forceScale;
        s.hy[i] *= forceScale;
        s.ht[i] *= torqueScale;
    }
}

} // namespace lbdem
