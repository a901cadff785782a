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
    long maxAttempts = 0;                  // 0: 1000 per disc
};

/// Throws std::runtime_error if the discs do not fit within the attempts.
std::vector<ParticleSpec> randomPacking(const PackingRequest& q);

} // namespace lbdem::dem
