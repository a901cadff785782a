// ParticleExchange: the four particle verbs of the strip decomposition, as LAMMPS names them.
//   migrate  - particles whose centre left the strip move to the neighbour, with their wall history;
//              pair records (contact and bond history) move to min(owner rank of their particles).
//   borders  - ghost copies of every owned particle within `ghostRange` of a strip edge go to the
//              neighbour; the lists are kept until the next neighbour build.
//   forward  - each step, owners refresh their ghosts' position and velocity.
//   reverse  - each step, the rank that computed a pair sends the reaction on a ghost to its owner,
//              pair by pair (not summed), so the owner can add it in its canonical order.
// Migration and ghost rebuilds happen together at neighbour builds (all ranks at once), when some
// particle has moved more than half the skin; between builds a particle may be up to skin/2 past
// its strip edge, which the ghost range covers. Strips must be at least ghostRange wide.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <utility>
#include <vector>

#include "decomposition/StripLayout.hpp"
#include "lbdem/dem/ParticleSystem.hpp"

namespace lbdem {

class ParticleExchange {
public:
    ParticleExchange(MPI_Comm comm, const StripLayout& layout, double dx, double ghostRange);

    /// The rank whose strip holds x (positions outside the domain go to the nearest strip).
    int ownerOf(double x) const;
    double ghostRange() const { return ghostRange_; }

    void migrate(dem::ParticleSystem& sys);
    void borders(dem::ParticleSystem& sys);
    void forward(dem::ParticleSystem& sys);
    /// After ParticleSystem::buildPairs: tells the owners which reactions to expect, in message
    /// order, and installs the slots on this rank (ParticleSystem::setIncoming).
    void announceReactions(dem::ParticleSystem& sys);
    void reverse(dem::ParticleSystem& sys);
    /// The held hydrodynamic load of the owned particles (store hx, hy, ht in SI: force and torque
    /// scale factors from lattice units) from per-column partials: partials of ghosts go to their
    /// owners, and every particle adds its partials in global column order (left neighbour's, its
    /// own, right neighbour's), so the load is the same bit for bit at any rank count.
    void reduceHydro(dem::ParticleSystem& sys, const std::vector<dem::PartialLoad>& partials, double forceScale,
                     double torqueScale);

    /// All ranks' keys, sorted (for global bond numbering).
    std::vector<std::pair<std::int64_t, std::int64_t>>
    allKeys(const std::vector<std::pair<std::int64_t, std::int64_t>>& local) const;


private:
    /// Sends `toLeft`/`toRight` and receives from the neighbours; `knownSizes` skips the size
    /// handshake when both sides already know the counts (forward and reverse).
    void swap(std::vector<double>& toLeft, std::vector<double>& toRight, std::vector<double>& fromLeft,
              std::vector<double>& fromRight, bool knownSizes);

    MPI_Comm comm_;
    int rank_ = 0, ranks_ = 1;
    int left_ = -1, right_ = -1; // neighbour ranks (-1: domain edge)
    std::vector<double> edges_;  // strip edges in metres, ranks + 1
    double ghostRange_;
    std::vector<int> sendLeft_, sendRight_; // owned indices ghosted to each side
    int ghostsFromLeft_ = 0, ghostsFromRight_ = 0;
    int reactionsFromLeft_ = 0, reactionsFromRight_ = 0;
    std::vector<double> bufTL_, bufTR_, bufFL_, bufFR_;
    std::vector<std::pair<std::int64_t, int>> idIndex_;
};

} // namespace lbdem
