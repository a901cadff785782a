#include "lbdem/decomposition/BlockHalo.hpp"

#include <algorithm>
#include <map>

namespace lbdem {

namespace {
constexpr int kTag = 201;
} // namespace

BlockHalo::BlockHalo(MPI_Comm comm, const BlockLayout& layout,
                     const std::vector<PopulationField<D2Q9>*>& fields, bool allNine)
    : comm_(comm) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    const std::vector<int>& mine = layout.owned(rank);
    std::map<int, std::size_t> local; // block id -> index in `mine`
    for (std::size_t k = 0; k < mine.size(); ++k) local[mine[k]] = k;
    remote_.assign(mine.size(), 0);
    auto ref = [&](int id, int x, int y, int i) {
        const std::size_t k = local.at(id);
        const PopulationField<D2Q9>& f = *fields[k];
        return Ref{static_cast<int>(k),
                   static_cast<std::size_t>(f.dir(i) - f.dir(0)) + static_cast<std::size_t>(f.index(x, y))};
    };
    std::map<int, Peer> peers;
    const int NX = layout.nx(), NY = layout.ny();
    // every rank walks every block's ghosts in the same order: sender and receiver agree on it
    for (int id = 0; id < layout.blocks(); ++id) {
        const int q = layout.owner(id);
        const BlockFrame fr = layout.frame(id);
        for (int gx = -1; gx <= fr.nx; ++gx)
            for (int gy = -1; gy <= fr.ny; ++gy) {
                const bool outX = gx < 0 || gx >= fr.nx, outY = gy < 0 || gy >= fr.ny;
                if (!outX && !outY) continue;
                const bool haloX = !(gx < 0 ? fr.leftIsDomainEdge : fr.rightIsDomainEdge);
                const bool haloY = gy < 0 ? fr.haloBelow : fr.haloAbove;
                if ((outX && !haloX) || (outY && !haloY)) continue; // a boundary rule fills it
                const int X = fr.x0 + gx, Y = fr.y0 + gy;
                const int sx = (X + NX) % NX, sy = (Y + NY) % NY;
                const int src = layout.blockAt(sx, sy), p = layout.owner(src);
                if (q != rank && p != rank) continue;
                const BlockFrame fs = layout.frame(src);
                const bool full =
                    allNine || (X == sx && Y == sy && (X == 0 || X == NX - 1 || Y == 0 || Y == NY - 1));
                for (int i = 0; i < d2q9::Q; ++i) {
                    const int tx = gx + d2q9::cx[static_cast<std::size_t>(i)],
                              ty = gy + d2q9::cy[static_cast<std::size_t>(i)];
                    // into the block, or into a ghost row its own boundary rules fill (a strip's
                    // periodic y wraps that row into the block)
                    const bool enters = tx >= 0 && tx < fr.nx && ty >= (fr.haloBelow ? 0 : -1) &&
                                        ty < (fr.haloAbove ? fr.ny : fr.ny + 1);
                    if (!full && !enters) continue;
                    if (q == rank && p == rank) {
                        copyTo_.push_back(ref(id, gx, gy, i));
                        copyFrom_.push_back(ref(src, sx - fs.x0, sy - fs.y0, i));
                    } else if (q == rank) {
                        Peer& peer = peers[p];
                        peer.recv.push_back(ref(id, gx, gy, i));
                        char& c = remote_[local.at(id)];
                        c = std::max(c, static_cast<char>(outY ? kRemote : kRemoteSides));
                    } else {
                        peers[q].send.push_back(ref(src, sx - fs.x0, sy - fs.y0, i));
                    }
                }
            }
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

std::size_t BlockHalo::bytesPerExchange() const {
    std::size_t n = 0;
    for (const Peer& p : peers_) n += p.sendBuf.size() * sizeof(double);
    return n;
}

void BlockHalo::bind(const std::vector<PopulationField<D2Q9>*>& fields) {
    for (std::size_t k = 0; k < fields.size(); ++k) base_[k] = fields[k]->dir(0);
}

void BlockHalo::start(const std::vector<PopulationField<D2Q9>*>& fields) {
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

void BlockHalo::finish(const std::vector<PopulationField<D2Q9>*>& fields) {
    bind(fields);
    MPI_Waitall(static_cast<int>(req_.size()), req_.data(), MPI_STATUSES_IGNORE);
    for (const Peer& p : peers_)
        for (std::size_t k = 0; k < p.recv.size(); ++k)
            base_[static_cast<std::size_t>(p.recv[k].block)][p.recv[k].offset] = p.recvBuf[k];
}

} // namespace lbdem
