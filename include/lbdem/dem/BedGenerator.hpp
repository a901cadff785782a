// Seeded random placement of non-overlapping discs in a box (the first stage of bed preparation;
// deposition and settling are ordinary DEM runs). Diameters uniform in [dmin, dmax]. Same seed,
// same binary: same bed on every rank and every run.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "lbdem/dem/ParticleStore.hpp"

namespace lbdem::dem {

struct PackingRequest {
    std::uint64_t seed = 1;
    long count = 0;
    double dmin = 0, dmax = 0;
    std::array<double, 4> box{0, 0, 0, 0}; // xmin, ymin, xmax, ymax (centres keep r from the box)
    long attemptsBase = 0;                 // 0: 100000 attempts ...
    long attemptsPerDisc = 0;              // ... plus (0:) 50 per disc placed, at most
};

/// Throws std::runtime_error if the discs do not fit within the attempts, saying how many it
/// placed and the cover they reached. The budget leaves every placement that succeeds within it
/// as it was (the same random stream): jet_bed_small, the densest bed of cases/ (45 % cover),
/// takes 18 attempts per disc on average over 450 seeds, 32 at most.
std::vector<ParticleSpec> randomPacking(const PackingRequest& q);

} // namespace lbdem::dem
