// ParticleExchange: the four particle verbs between a rank and its peers (the ranks owning a strip
// or a block near its own, ParticleDomain), as LAMMPS names them.
//   migrate  - particles whose centre left the rank's strip or blocks move to the new owner, with
//              their wall history; pair records (contact and bond history) move to min(owner rank
//              of their particles).
//   borders  - ghost copies of every owned particle go to each rank owning a strip or block closer
//              than `ghostRange`; the lists are kept until the next neighbour build.
//   forward  - each step, owners refresh their ghosts' position and velocity.
//   reverse  - each step, the rank that computed a pair sends the reaction on a ghost to its owner,
//              pair by pair (not summed), so the owner can add it in its canonical order.
// Migration and ghost rebuilds happen together at neighbour builds (all ranks at once), when some
// particle has moved more than half the skin; between builds a particle may be up to skin/2 past
// its owner's edge. Peers are the ranks closer than ghostRange + skin, so that a ghost, a migrant
// and a pair record always go to a peer. One message per peer and verb, peers in ascending order.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "lbdem/coupling/Loads.hpp"
#include "lbdem/decomposition/ParticleDomain.hpp"
#include "lbdem/dem/ParticleSystem.hpp"

namespace lbdem {

/// The partial loads of one lattice block (SolidCoupling): partials[k] is a whole column's sum
/// unless split[k]; then its terms[first[k] ...] (count[k] links, in row order) continue in the
/// blocks above or below, which start at other rows than `row0`.
struct BlockLoads {
    const std::vector<coupling::PartialLoad>* partials;
    const std::vector<std::uint8_t>* split;
    const std::vector<int>* first;
    const std::vector<int>* count;
    const std::vector<coupling::LinkLoad>* terms;
    int row0;
};

class ParticleExchange {
public:
    ParticleExchange(MPI_Comm comm, ParticleDomain domain, double ghostRange, double skin);

    /// The rank whose strip or block holds (x, y) (positions outside the domain: the nearest).
    int ownerOf(double x, double y) const { return domain_.ownerOf(x, y); }
    double ghostRange() const { return ghostRange_; }
    const std::vector<int>& peers() const { return peers_; }

    void migrate(dem::ParticleSystem& sys);
    void borders(dem::ParticleSystem& sys);
    void forward(dem::ParticleSystem& sys);
    /// After ParticleSystem::buildPairs: tells the owners which reactions to expect, in message
    /// order, and installs the slots on this rank (ParticleSystem::setIncoming).
    void announceReactions(dem::ParticleSystem& sys);
    void reverse(dem::ParticleSystem& sys);
    /// The held hydrodynamic load of the owned particles (store hx, hy, ht in SI: force and torque
    /// scale factors from lattice units) from the blocks' per-(particle, column) partials: those of
    /// ghosts go to their owners; every particle adds its column partials in global column order,
    /// and a column cut by blocks link by link, the blocks' terms in row order (the order of a
    /// whole column's sum): the same bits on any decomposition and rank count.
    void reduceHydro(dem::ParticleSystem& sys, const std::vector<BlockLoads>& blocks, double forceScale,
                     double torqueScale);

    /// All ranks' keys, sorted (for global bond numbering).
    std::vector<std::pair<std::int64_t, std::int64_t>>
    allKeys(const std::vector<std::pair<std::int64_t, std::int64_t>>& local) const;

private:
    /// Sends to_[k] to peer k and receives from_[k] from it; `knownSizes` skips the size handshake
    /// when both sides already know the counts (forward and reverse).
    void swap(bool knownSizes);
    /// The index of `rank` among the peers; throws std::runtime_error naming `what` and `id` if it
    /// is none.
    std::size_t peerOf(int rank, const char* what, std::int64_t id) const;

    MPI_Comm comm_;
    int rank_ = 0, ranks_ = 1;
    ParticleDomain domain_;
    double ghostRange_;
    std::vector<int> peers_;                      // ascending
    std::vector<int> peerOf_;                     // by rank: index in peers_, -1 if not a peer
    std::vector<std::vector<int>> sendLists_;     // per peer: owned indices ghosted there
    std::vector<int> ghostsFrom_, reactionsFrom_; // per peer
    std::vector<std::vector<double>> to_, from_;  // per peer
    std::vector<std::size_t> marks_;              // per peer: where the pair count sits in to_
    std::vector<long> sendSizes_, recvSizes_;
    std::vector<MPI_Request> requests_;
    std::vector<int> near_;
    std::vector<std::pair<std::int64_t, int>> idIndex_;
    struct Piece {                     // a block's part of one particle's column load (reduceHydro)
        int local, column, row, terms; // terms 0: a whole column's (fx, fy, t)
        const double* v;               // its values (fx, fy, t per term), in place
    };
    std::vector<Piece> pieces_, sorted_;
    std::vector<int> pieceStart_, pieceFill_; // per owned particle: its first entry in sorted_
    std::vector<int> source_;                 // per owned particle: where its partials come from
};

} // namespace lbdem
