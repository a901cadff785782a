#include "lbdem/decomposition/BlockHalo.hpp"

#include <algorithm>
#include <array>
#include <map>

namespace lbdem {

namespace {
constexpr int kTag = 201;
} // namespace

template <class L>
BlockHalo<L>::BlockHalo(MPI_Comm comm, const BlockLayout& layout,
                        const std::vector<PopulationField<L>*>& fields, bool allNine)
    : comm_(comm) {
    constexpr int D = L::D;
    using Cell = std::array<int, D>;
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    const std::vector<int>& mine = layout.owned(rank);
    std::map<int, std::size_t> local; // block id -> index in `mine`
    for (std::size_t k = 0; k < mine.size(); ++k) local[mine[k]] = k;
    remote_.assign(mine.size(), 0);
    auto ref = [&](int id, const Cell& x, int i) {
        const std::size_t k = local.at(id);
        const PopulationField<L>& f = *fields[k];
        return Ref{static_cast<int>(k),
                   static_cast<std::size_t>(f.dir(i) - f.dir(0)) + static_cast<std::size_t>(f.index(x))};
    };
    auto blockAt = [&](const Cell& x) {
        if constexpr (D == 2)
            return layout.blockAt(x[0], x[1]);
        else
            return layout.blockAt(x[0], x[1], x[2]);
    };
    std::map<int, Peer> peers;
    // every rank walks every block's ghosts in the same order: sender and receiver agree on it
    for (int id = 0; id < layout.blocks(); ++id) {
        const int q = layout.owner(id);
        const BlockFrame fr = layout.frame(id);
        const Cell n = extentOf<L>(fr);
        Cell lo, hi;
        for (int d = 0; d < D; ++d) lo[d] = -1, hi[d] = n[d];
        forBox<D>(lo, hi, [&](const Cell& g) {
            bool out = false, outBeyondX = false, ruled = false;
            for (int d = 0; d < D; ++d) {
                if (g[d] >= 0 && g[d] < n[d]) continue;
                out = true;
                outBeyondX = outBeyondX || d > 0;
                ruled = ruled || !fr.halo(d, g[d] >= n[d] ? 1 : 0); // a boundary rule fills it
            }
            if (!out || ruled) return;
            Cell X, S;
            bool inside = true, outermost = false;
            for (int d = 0; d < D; ++d) {
                const int N = layout.n(d);
                X[d] = fr.origin(d) + g[d];
                S[d] = (X[d] + N) % N;
                inside = inside && X[d] == S[d];
                outermost = outermost || X[d] == 0 || X[d] == N - 1;
            }
            const int src = blockAt(S), p = layout.owner(src);
            if (q != rank && p != rank) return;
            const BlockFrame fs = layout.frame(src);
            Cell from;
            for (int d = 0; d < D; ++d) from[d] = S[d] - fs.origin(d);
            const bool full = allNine || (inside && outermost);
            for (int i = 0; i < L::Q; ++i) {
                // into the block, or into a ghost row (layer) its own boundary rules fill (a strip's
                // periodic y wraps that row into the block)
                bool enters = true;
                for (int d = 0; d < D; ++d) {
                    const int t = g[d] + L::c[static_cast<std::size_t>(i)][static_cast<std::size_t>(d)];
                    if (d == 0)
                        enters = enters && t >= 0 && t < n[0];
                    else
                        enters =
                            enters && t >= (fr.halo(d, 0) ? 0 : -1) && t < (fr.halo(d, 1) ? n[d] : n[d] + 1);
                }
                if (!full && !enters) continue;
                if (q == rank && p == rank) {
                    copyTo_.push_back(ref(id, g, i));
                    copyFrom_.push_back(ref(src, from, i));
                } else if (q == rank) {
                    Peer& peer = peers[p];
                    peer.recv.push_back(ref(id, g, i));
                    char& c = remote_[local.at(id)];
                    c = std::max(c, static_cast<char>(outBeyondX ? kRemote : kRemoteSides));
                } else {
                    peers[q].send.push_back(ref(src, from, i));
                }
            }
        });
    }
    for (auto& [r, peer] : peers) {
        peer.rank = r;
        peer.sendBuf.resize(peer.send.size());
        peer.recvBuf.resize(peer.recv.size());
        peers_.push_back(std::move(peer));
    }
    req_.assign(2 * peers_.size(), MPI_REQUEST_NULL);
    base_.resize(mine.size());
}

template <class L> std::size_t BlockHalo<L>::bytesPerExchange() const {
    std::size_t n = 0;
    for (const Peer& p : peers_) n += p.sendBuf.size() * sizeof(double);
    return n;
}

template <class L> void BlockHalo<L>::bind(const std::vector<PopulationField<L>*>& fields) {
    for (std::size_t k = 0; k < fields.size(); ++k) base_[k] = fields[k]->dir(0);
}

template <class L> void BlockHalo<L>::start(const std::vector<PopulationField<L>*>& fields) {
    bind(fields);
    for (std::size_t n = 0; n < peers_.size(); ++n) {
        Peer& p = peers_[n];
        MPI_Irecv(p.recvBuf.data(), static_cast<int>(p.recvBuf.size()), MPI_DOUBLE, p.rank, kTag, comm_,
                  &req_[2 * n]);
    }
    for (std::size_t n = 0; n < peers_.size(); ++n) {
        Peer& p = peers_[n];
        for (std::size_t k = 0; k < p.send.size(); ++k)
            p.sendBuf[k] = base_[static_cast<std::size_t>(p.send[k].block)][p.send[k].offset];
        MPI_Isend(p.sendBuf.data(), static_cast<int>(p.sendBuf.size()), MPI_DOUBLE, p.rank, kTag, comm_,
                  &req_[2 * n + 1]);
    }
    for (std::size_t k = 0; k < copyTo_.size(); ++k)
        base_[static_cast<std::size_t>(copyTo_[k].block)][copyTo_[k].offset] =
            base_[static_cast<std::size_t>(copyFrom_[k].block)][copyFrom_[k].offset];
}

template <class L> void BlockHalo<L>::finish(const std::vector<PopulationField<L>*>& fields) {
    bind(fields);
    MPI_Waitall(static_cast<int>(req_.size()), req_.data(), MPI_STATUSES_IGNORE);
    for (const Peer& p : peers_)
        for (std::size_t k = 0; k < p.recv.size(); ++k)
            base_[static_cast<std::size_t>(p.recv[k].block)][p.recv[k].offset] = p.recvBuf[k];
}

template class BlockHalo<D2Q9>;
template class BlockHalo<D3Q19>;

} // namespace lbdem
