// ParticleSystem: the serial DEM engine of one rank: the particle store, the pair records
// (contact and bond history, one per interacting pair this rank owns), the linked-cell neighbour
// build, the pair-force kernel, the per-particle force sum and the integrator. No MPI here: the
// exchange between ranks (decomposition/ParticleExchange) moves particles, ghosts, records and reaction
// forces between ranks through the hooks below.
//
// Invariants. A pair is owned (stored and computed) by min(owner rank of its two particles); a
// pair's force contributions land in two slots, 2p (lower id) and 2p + 1 (higher id); slots of a
// ghost particle are sent to its owner, which appends them as remote slots. Each owned particle
// sums its slots in the order of its partners' global ids, then walls, gravity and the external
// load: so the total force is the same bit for bit at every rank count.
// Integrator: velocity Verlet in kick-drift-kick form; forces use the positions at the full step
// and the velocities at the half step (as LAMMPS' granular styles do).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "lbdem/dem/Laws.hpp"
#include "lbdem/dem/ParticleStore.hpp"

namespace lbdem::dem {

/// The record of one interacting pair, keyed by the global ids (lo < hi).
struct Pair {
    int a = -1, b = -1; // local indices of lo and hi (valid between neighbour builds)
    std::int64_t lo = 0, hi = 0;
    PairHistory h;
    double d0 = 0.0;          // m, centre distance at bonding
    std::int32_t bondId = -1; // row in /bonds (>= 0 while bonded)
    std::uint8_t bonded = 0;
    double tension = 0.0, shear = 0.0; // N, last elastic bond forces (output)

    static constexpr int kPackDoubles = 9;
};

struct BrokenBond {
    std::int32_t bondId;
    std::int64_t lo, hi;
    double tension, shear; // at rupture
    double time;           // s
};

/// Domain walls acting on particles through the contact laws (left, right, bottom, top).
struct WallSpec {
    std::array<bool, kWalls> on{true, true, true, true};
    double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
};

class ParticleSystem {
public:
    ParticleSystem(const LawParams& laws, const WallSpec& walls, double density,
                   std::array<double, 2> gravity, double erosionThreshold, int rank);

    ParticleStore& store() { return store_; }
    const ParticleStore& store() const { return store_; }
    std::vector<Pair>& pairs() { return pairs_; }
    const std::vector<Pair>& pairs() const { return pairs_; }
    const std::vector<BrokenBond>& brokenBonds() const { return broken_; }
    /// Installs the broken-bond records of a checkpoint (each on exactly one rank).
    void restoreBrokenBonds(std::vector<BrokenBond> b) { broken_ = std::move(b); }
    const LawParams& laws() const { return laws_; }
    const WallSpec& walls() const { return walls_; }
    int rank() const { return rank_; }

    // --- neighbour build (after migration and ghost borders) ---
    /// Largest radius anywhere (all ranks): fixes the cell size together with the skin.
    void setGeometry(double maxRadius, double skin) {
        maxRadius_ = maxRadius;
        skin_ = skin;
    }
    double skin() const { return skin_; }
    double cutoff() const { return 2.0 * maxRadius_ + skin_; }
    /// Rebuilds the pair list from a linked-cell search (pairs closer than r_i + r_j + skin that this
    /// rank owns), carrying the history of the existing records. Throws std::runtime_error if an
    /// intact bond lost its partner (a bond longer than the ghost range: a bug or a blown-up run).
    void buildPairs();
    /// Slots for ghost particles, per owning rank: (slot, gid of the ghost, gid of its partner).
    struct OutgoingSlot {
        int slot;
        std::int64_t ghost, partner;
    };
    const std::vector<std::vector<OutgoingSlot>>& outgoing() const { return outgoing_; }
    int outgoingRank(std::size_t k) const { return outgoingRanks_[k]; }
    /// Installs the slots other ranks will fill for our owned particles, in message order, and
    /// builds the per-particle sorted sum. `remote` holds (gid of our particle, gid of its partner).
    void setIncoming(const std::vector<std::pair<std::int64_t, std::int64_t>>& remote);
    double* incomingContributions() { return contrib_.data() + 3 * 2 * pairs_.size(); }
    const double* contribution(int slot) const { return contrib_.data() + 3 * slot; }

    // --- one step ---
    void kickDrift(double dt);
    double maxDisplacementSq() const;
    void computePairForces(double time);
    void sumForces();
    void kick(double dt);

    // --- bonds ---
    /// Keys of the owned pairs within the bonding gap.
    std::vector<std::pair<std::int64_t, std::int64_t>> bondCandidates() const;
    /// Bonds the owned pairs whose key is in `sortedKeys` (global list, sorted: the index is the
    /// bond id). Returns how many it bonded.
    int createBonds(const std::vector<std::pair<std::int64_t, std::int64_t>>& sortedKeys);
    int intactBonds() const;

    // --- for tests and diagnostics (owned particles and owned pairs only) ---
    double kineticEnergy() const;
    double elasticEnergy() const; // springs of contacts, bonds and rolling (exact for linear springs)
    /// Largest overlap relative to the smaller radius, over owned pairs.
    double maxRelativeOverlap(int* which = nullptr) const; // `which`: the pair (-1: none)
    /// Serial step for a single rank without ghosts (tests): kick-drift, rebuild when needed, forces, kick.
    void stepSerial(double dt, double time);

private:
    // the neighbour build's steps (buildPairs)
    void binParticles();       // linked cells of the cutoff size
    void findCandidates();     // pairs within r_i + r_j + skin that this rank owns, in scratch_
    void sortCandidates();     // by key (lo, hi), without a comparison sort
    void carryHistory();       // the surviving records' history; intact bonds beyond the reach
    void assignReverseSlots(); // the slots of pairs with a ghost, by owner rank
    template <class Tangential, bool Bonds> void pairKernel(double time);
    void wallForce(int i, int wall, double& fx, double& fy, double& t);

    LawParams laws_;
    WallSpec walls_;
    ParticleStore store_;
    std::array<double, 2> gravity_;
    double erosionThreshold_;
    int rank_;
    double maxRadius_ = 0.0, skin_ = 0.0;
    std::vector<Pair> pairs_;
    std::vector<BrokenBond> broken_;
    std::vector<double> contrib_; // 3 per slot: fx, fy, torque
    std::vector<std::vector<OutgoingSlot>> outgoing_;
    std::vector<int> outgoingRanks_;
    std::vector<int> sumStart_, sumSlot_; // CSR over owned particles, slots sorted by partner id
    // cell-list scratch
    std::vector<int> cellStart_, cellItems_, cellOf_, idOrder_, idRank_, bucket_;
    int ncx_ = 0, ncy_ = 0; // linked cells of the last binning
    std::vector<Pair> scratch_, sorted_;
};

} // namespace lbdem::dem
