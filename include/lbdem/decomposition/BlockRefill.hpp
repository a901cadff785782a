// BlockRefill: the cells a particle uncovered this step (refilled by SolidCoupling) on the outer
// ring of a block (a strip's or a METIS block's), sent to the blocks that hold them as ghosts,
// before the link fills read them (a link's second node, the kernel's pull). Each side derives the list from
// its own solid map (the maps agree on every cell both see): the owner from its refilled edge cells, the
// holder from its refilled ghost cells. Per peer rank, one message of the nine populations of each cell,
// cells in global (x, y) order; copies between a rank's own blocks; no message where neither side has a cell.
#pragma once

#include <mpi.h>

#include <array>
#include <cstdint>
#include <vector>

#include "lbdem/decomposition/BlockPartition.hpp"
#include "lbdem/lbm/PopulationField.hpp"

namespace lbdem {

class BlockRefill {
public:
    using Cells = std::vector<std::array<int, 2>>; // local (x, y) of one block
    BlockRefill(MPI_Comm comm, const BlockLayout& layout);

    /// `fields`, `edge`, `ghost`: per owned block (BlockLayout::owned order), its current
    /// populations, its refilled outer-ring cells and its refilled ghost cells.
    void exchange(const std::vector<PopulationField<D2Q9>*>& fields, const std::vector<const Cells*>& edge,
                  const std::vector<const Cells*>& ghost);

private:
    struct Peer {
        int rank;
        std::vector<std::int64_t> send, recv; // global cell keys x * ny + y, sorted, unique
        std::vector<double> sendBuf, recvBuf;
    };
    struct Target { // a ghost cell of an owned block to fill from a received cell
        int block, x, y;
        std::size_t peer;
        std::int64_t key;
    };
    /// The wrapped global cell of (x, y); false when it lies outside a non-periodic domain.
    bool wrap(int& x, int& y) const;

    MPI_Comm comm_;
    const BlockLayout& layout_;
    int rank_ = 0;
    std::vector<int> local_;  // block id -> index among this rank's blocks (-1: another rank's)
    std::vector<Peer> peers_; // the ranks owning a block next to one of ours, ascending
    std::vector<int> peerOf_; // rank -> index in peers_ (-1: none)
    std::vector<Target> targets_;
    std::vector<MPI_Request> req_;
};

} // namespace lbdem
