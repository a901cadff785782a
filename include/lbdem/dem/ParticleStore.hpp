// ParticleStore: the discs known to one rank, struct of arrays. Indices [0, owned()) are the
// particles whose centre lies in this rank's strip or blocks (as of the last neighbour build);
// indices [owned(), size()) are ghost copies of other ranks' particles within interaction range.
// SI units: m, m/s, rad/s, kg/m (mass per metre of thickness), N/m, N m/m. Global ids are dense,
// 0..N-1, assigned when the bed is made; they fix every summation order.
#pragma once

#include <cstdint>
#include <numbers>
#include <vector>

#include "lbdem/dem/Laws.hpp"

namespace lbdem::dem {

enum class Motion : std::uint8_t { Free = 0, Fixed = 1, Driven = 2 };

constexpr int kWalls = 4; // left, right, bottom, top: per-particle wall-contact history slots

/// One particle as a scene or a bed file gives it (global description, before distribution).
struct ParticleSpec {
    std::int64_t id = 0;
    double x = 0, y = 0, r = 0;
    Motion motion = Motion::Free;
    double vx = 0, vy = 0, w = 0; // initial, or prescribed for Driven
};

class ParticleStore {
public:
    // Records exchanged between ranks, packed as doubles (ids are exact below 2^53).
    static constexpr int kMigrateDoubles = 19 + 2 * kWalls;
    static constexpr int kGhostDoubles = 10;
    static constexpr int kForwardDoubles = 5;

    explicit ParticleStore(double density = 0.0) : density_(density) {}

    int size() const { return static_cast<int>(id.size()); }
    int owned() const { return owned_; }
    int ghosts() const { return size() - owned_; }
    double density() const { return density_; }

    /// Appends an owned particle (only while there are no ghosts).
    void addOwned(const ParticleSpec& p);
    /// Removes the ghosts.
    void clearGhosts() { resize(owned_); }
    /// Removes owned particles whose flag is set (no ghosts may exist), keeping the order of the rest.
    void removeOwned(const std::vector<std::uint8_t>& remove);

    void packMigrate(int i, std::vector<double>& out) const;
    void unpackMigrate(const double* in); // appends an owned particle (no ghosts may exist)
    void packGhost(int i, std::vector<double>& out) const;
    void unpackGhost(const double* in, int ownerRank); // appends a ghost
    void packForward(int i, double* out) const;
    void unpackForward(int i, const double* in);

    double kineticEnergy(int i) const {
        return 0.5 * m[i] * (vx[i] * vx[i] + vy[i] * vy[i]) + 0.5 * inertia[i] * w[i] * w[i];
    }

    // --- the arrays (owned then ghosts) ---
    std::vector<std::int64_t> id;
    std::vector<Motion> motion;
    std::vector<std::uint8_t> eroded;
    std::vector<int> rank;               // owning rank (this rank for owned particles)
    std::vector<double> x, y, vx, vy, w; // position, velocity, angular velocity
    std::vector<double> r, m, invM, inertia, invI;
    std::vector<double> fx, fy, t;        // total force and torque of the last evaluation
    std::vector<double> hx, hy, ht;       // external (hydrodynamic) load, held over sub-steps
    std::vector<double> dvx, dvy, dw;     // prescribed velocity of a Driven particle
    std::vector<double> x0, y0;           // position at the last neighbour build (owned)
    std::vector<PairHistory> wallHistory; // kWalls per particle (owned)
    // State a fluid coupling keeps with the grain, carried by migration and to ghosts at every
    // neighbour build, so every rank continues it alike: where the solid map last placed the
    // grain's circle (lattice coordinates; NaN: not placed yet). Nothing in the DEM reads it.
    std::vector<double> mapX, mapY;

private:
    void resize(int n);
    void setMass(int i);
    double density_ = 0.0;
    int owned_ = 0;
};

} // namespace lbdem::dem
