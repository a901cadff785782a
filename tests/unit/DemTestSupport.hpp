// Shared set-up of the serial DEM unit tests (TestDem.cpp, TestPieces.cpp): the grain of the jet
// beds (2230 kg/m^3, r = 1.5 mm, k_n = 1.1e5 N/m), its mass, no walls, a ParticleSystem on one
// rank, and the first force evaluation.
#pragma once

#include <array>
#include <cmath>
#include <numbers>

#include "lbdem/dem/ParticleSystem.hpp"

namespace lbdem::dem::testing {

constexpr double kRho = 2230.0, kR = 1.5e-3, kKn = 1.1e5;

inline double discMass(double r) {
    return kRho * std::numbers::pi * r * r;
}

inline WallSpec noWalls() {
    WallSpec w;
    w.on = {false, false, false, false};
    return w;
}

inline ParticleSystem makeSystem(const LawParams& p, double dt, const WallSpec& w = noWalls(),
                                 std::array<double, 2> g = {0.0, 0.0}, double erosionThreshold = 1e30,
                                 int rank = 0) {
    LawParams q = p;
    q.dt = dt;
    ParticleSystem s(q, w, kRho, g, erosionThreshold, rank);
    s.setGeometry(kR * 1.2, 0.3 * kR);
    return s;
}

/// Pairs, no incoming ghosts, the first forces.
inline void start(ParticleSystem& s) {
    s.buildPairs();
    s.setIncoming({});
    s.computePairForces(0.0);
    s.sumForces();
}

} // namespace lbdem::dem::testing
