// The hydrodynamic loads the coupling hands to the particles: one link's term, and a particle's
// partial sum over one lattice column (summed in global column order by the decomposition, so the
// load is the same bit for bit at any rank count). Lattice units.
#pragma once

#include <cstdint>

namespace lbdem::coupling {

/// Part of a particle's hydrodynamic load: force and torque about its centre from the lattice
/// links of one column (lattice units), summed by the owner in column order.
struct PartialLoad {
    std::int64_t particle; // global id (negative: not a particle, e.g. a fixed ring)
    int column;            // global lattice column
    int local;             // the particle's index in this rank's store (-1: none)
    double fx, fy, t;
};

/// The hydrodynamic term of one lattice link (lattice units): force and torque about the centre.
struct LinkLoad {
    double fx, fy, t;
};

} // namespace lbdem::coupling
