#include "lbdem/decomposition/BlockRefill.hpp"

#include <algorithm>
#include <set>

namespace lbdem {

namespace {
constexpr int kTag = 203;
} // namespace

BlockRefill::BlockRefill(MPI_Comm comm, const BlockLayout& layout) : comm_(comm), layout_(layout) {
    int ranks = 1;
    MPI_Comm_rank(comm, &rank_);
    MPI_Comm_size(comm, &ranks);
    local_.assign(static_cast<std::size_t>(layout.blocks()), -1);
    const std::vector<int>& mine = layout.owned(rank_);
    for (std::size_t k = 0; k < mine.size(); ++k)
        local_[static_cast<std::size_t>(mine[k])] = static_cast<int>(k);
    // the peers: owners of the blocks around ours (the eight neighbours, periodic images included)
    std::set<int> near;
    const int bx = layout.blocksX(), by = layout.blocksY();
    for (int id : mine)
        for (int di = -1; di <= 1; ++di)
            for (int dj = -1; dj <= 1; ++dj) {
                int i = id / by + di, j = id % by + dj;
                if (i < 0 || i >= bx) {
                    if (!layout.periodicX()) continue;
                    i = (i + bx) % bx;
                }
                if (j < 0 || j >= by) {
                    if (!layout.periodicY()) continue;
                    j = (j + by) % by;
                }
                const int q = layout.owner(i * by + j);
                if (q != rank_) near.insert(q);
            }
    peerOf_.assign(static_cast<std::size_t>(ranks), -1);
    for (int q : near) {
        peerOf_[static_cast<std::size_t>(q)] = static_cast<int>(peers_.size());
        peers_.push_back({q, {}, {}, {}, {}});
    }
    req_.reserve(2 * peers_.size());
}

bool BlockRefill::wrap(int& x, int& y) const {
    const int nx = layout_.nx(), ny = layout_.ny();
    if (x < 0 || x >= nx) {
        if (!layout_.periodicX()) return false;
        x = (x + nx) % nx;
    }
    if (y < 0 || y >= ny) {
        if (!layout_.periodicY()) return false;
        y = (y + ny) % ny;
    }
    return true;
}

void BlockRefill::exchange(const std::vector<PopulationField<D2Q9>*>& fields,
                           const std::vector<const Cells*>& edge, const std::vector<const Cells*>& ghost) {
    const std::vector<int>& mine = layout_.owned(rank_);
    const std::int64_t NY = layout_.ny();
    for (Peer& p : peers_) {
        p.send.clear();
        p.recv.clear();
    }
    targets_.clear();
    auto copy = [](const PopulationField<D2Q9>& from, int fx, int fy, PopulationField<D2Q9>& to, int tx,
                   int ty) {
        for (int i = 0; i < d2q9::Q; ++i) to.at(i, tx, ty) = from.at(i, fx, fy);
    };
    // what this rank's refilled ring cells are to other blocks: copies here, messages to peers
    for (std::size_t k = 0; k < mine.size(); ++k) {
        const BlockFrame fa = layout_.frame(mine[k]);
        for (const auto& [lx, ly] : *edge[k]) {
            const int gx = fa.x0 + lx, gy = fa.y0 + ly;
            for (int ox = -1; ox <= 1; ++ox)
                for (int oy = -1; oy <= 1; ++oy) {
                    const int ax = lx + ox, ay = ly + oy;
                    if (ax >= 0 && ax < fa.nx && ay >= 0 && ay < fa.ny) continue; // inside the block
                    int wx = gx + ox, wy = gy + oy;
                    if (!wrap(wx, wy)) continue;
                    const int b = layout_.blockAt(wx, wy), q = layout_.owner(b);
                    if (q != rank_) {
                        peers_[static_cast<std::size_t>(peerOf_[static_cast<std::size_t>(q)])].send.push_back(
                            gx * NY + gy);
                        continue;
                    }
                    const BlockFrame fb = layout_.frame(b); // the ghost image of (gx, gy) in block b
                    const int bx = gx + (wx - gx - ox) - fb.x0, by = gy + (wy - gy - oy) - fb.y0;
                    copy(*fields[k], lx, ly,
                         *fields[static_cast<std::size_t>(local_[static_cast<std::size_t>(b)])], bx, by);
                }
        }
    }
    // the ghost cells that other ranks refill
    for (std::size_t k = 0; k < mine.size(); ++k) {
        const BlockFrame fb = layout_.frame(mine[k]);
        for (const auto& [lx, ly] : *ghost[k]) {
            int wx = fb.x0 + lx, wy = fb.y0 + ly;
            if (!wrap(wx, wy)) continue; // outside the domain: a boundary rule's cell
            const int p = layout_.owner(layout_.blockAt(wx, wy));
            if (p == rank_) continue; // copied above
            const std::size_t n = static_cast<std::size_t>(peerOf_[static_cast<std::size_t>(p)]);
            peers_[n].recv.push_back(wx * NY + wy);
            targets_.push_back({static_cast<int>(k), lx, ly, n, wx * NY + wy});
        }
    }
    req_.clear();
    for (Peer& p : peers_) {
        std::sort(p.recv.begin(), p.recv.end());
        p.recv.erase(std::unique(p.recv.begin(), p.recv.end()), p.recv.end());
        if (p.recv.empty()) continue;
        p.recvBuf.resize(p.recv.size() * d2q9::Q);
        req_.emplace_back();
        MPI_Irecv(p.recvBuf.data(), static_cast<int>(p.recvBuf.size()), MPI_DOUBLE, p.rank, kTag, comm_,
                  &req_.back());
    }
    for (Peer& p : peers_) {
        std::sort(p.send.begin(), p.send.end());
        p.send.erase(std::unique(p.send.begin(), p.send.end()), p.send.end());
        if (p.send.empty()) continue;
        p.sendBuf.resize(p.send.size() * d2q9::Q);
        for (std::size_t c = 0; c < p.send.size(); ++c) {
            const int gx = static_cast<int>(p.send[c] / NY), gy = static_cast<int>(p.send[c] % NY);
            const int b = layout_.blockAt(gx, gy);
            const BlockFrame fa = layout_.frame(b);
            const PopulationField<D2Q9>& f =
                *fields[static_cast<std::size_t>(local_[static_cast<std::size_t>(b)])];
            for (int i = 0; i < d2q9::Q; ++i)
                p.sendBuf[c * d2q9::Q + static_cast<std::size_t>(i)] = f.at(i, gx - fa.x0, gy - fa.y0);
        }
        req_.emplace_back();
        MPI_Isend(p.sendBuf.data(), static_cast<int>(p.sendBuf.size()), MPI_DOUBLE, p.rank, kTag, comm_,
                  &req_.back());
    }
    if (req_.empty()) return;
    MPI_Waitall(static_cast<int>(req_.size()), req_.data(), MPI_STATUSES_IGNORE);
    for (const Target& t : targets_) {
        const Peer& p = peers_[t.peer];
        const std::size_t c =
            static_cast<std::size_t>(std::lower_bound(p.recv.begin(), p.recv.end(), t.key) - p.recv.begin());
        PopulationField<D2Q9>& f = *fields[static_cast<std::size_t>(t.block)];
        for (int i = 0; i < d2q9::Q; ++i)
            f.at(i, t.x, t.y) = p.recvBuf[c * d2q9::Q + static_cast<std::size_t>(i)];
    }
}

} // namespace lbdem
