// BlockHalo<L>: the halo exchange of the blocks (strips, slabs or METIS blocks) of stencil L through a
// neighbour list, in the steps
// of a halo copy (post receives, pack and send, local copies, [interior work], wait, unpack). Each ghost cell
// of an owned block that lies in the domain, or is the periodic image of a domain cell, is filled
// from the block owning that cell: a copy when it is on this rank, else part of the one message
// per neighbour rank and exchange, whose (cell, direction) order both sides derive from the
// global layout. What travels: the populations entering the block or a ghost row (layer) its own
// boundary rules fill (a strip's periodic y, a slab's periodic y and z; in 2D three through a face
// cell, one through a corner; in 3D five through a face, one through an edge, none through a
// corner), every population for the domain's outermost cells (pressure boundaries extrapolate from
// those cells). Faces, edges and corners are all ghost cells of the one walk. Index lists, buffers
// and requests are made once.
#pragma once

#include <mpi.h>

#include <cstddef>
#include <vector>

#include "lbdem/decomposition/BlockPartition.hpp"
#include "lbdem/lbm/PopulationField.hpp"

namespace lbdem {

/// What an owned block may do while the halo's messages travel: everything (all its ghosts come
/// from this rank: Local), its columns away from the sides (only its ghost columns or planes -1
/// and nx come from another rank, as a strip's or slab's: Sides), or nothing (Remote).
enum class HaloOverlap { Local, Sides, Remote };

template <class L> class BlockHalo {
public:
    using Overlap = HaloOverlap;
    /// `fields`: the current populations of this rank's blocks, in BlockLayout::owned order (their
    /// sizes fix the offsets; the two fields of a block swap each step but share the layout).
    /// `allNine`: every population of every ghost cell travels (coupled scenes: the refills read
    /// the density of ghost cells).
    BlockHalo(MPI_Comm comm, const BlockLayout& layout, const std::vector<PopulationField<L>*>& fields,
              bool allNine = false);

    /// Posts the receives, packs and sends the remote values, copies the local ones.
    void start(const std::vector<PopulationField<L>*>& fields);
    /// Waits for the messages and writes them into the ghost cells.
    void finish(const std::vector<PopulationField<L>*>& fields);

    Overlap overlap(std::size_t k) const {
        return remote_[k] == 0              ? Overlap::Local
               : remote_[k] == kRemoteSides ? Overlap::Sides
                                            : Overlap::Remote;
    }
    std::size_t bytesPerExchange() const; // sent by this rank

private:
    struct Ref { // one population of one owned block: fields[block]->dir(0)[offset]
        int block;
        std::size_t offset;
    };
    struct Peer {
        int rank;
        std::vector<Ref> send, recv;
        std::vector<double> sendBuf, recvBuf;
    };
    void bind(const std::vector<PopulationField<L>*>& fields);
    static constexpr char kRemoteSides = 1, kRemote = 2;

    MPI_Comm comm_;
    std::vector<Peer> peers_;
    std::vector<Ref> copyFrom_, copyTo_;
    std::vector<char> remote_;
    std::vector<double*> base_; // this exchange's fields
    std::vector<MPI_Request> req_;
};

} // namespace lbdem
