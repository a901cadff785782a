// series.csv's column groups, by name, in the order a row carries their values: the one list that
// Simulation::seriesColumns (the header), writeSeriesRow and trackedState (the values) all use.
#pragma once

#include <array>

namespace lbdem::series {

constexpr std::array<const char*, 2> kTime{"time", "step"};
// a scene with a fluid
constexpr std::array<const char*, 4> kFluid{"mass", "mass_drift", "max_speed", "max_mach"};
// fluid and particles: the mass that covered cells took away and refilled cells brought
constexpr std::array<const char*, 3> kCoupling{"covered_mass", "refilled_mass", "mass_balance_drift"};
// particles
constexpr std::array<const char*, 7> kParticles{"kinetic_energy",  "intact_bonds",         "broken_bonds",
                                                "eroded_count",    "eroded_mass_fraction", "max_overlap",
                                                "neighbour_builds"};
// per particle of output.track, prefixed "p<id>_"; the fluid's load too in a coupled scene
constexpr std::array<const char*, 8> kTracked{"x", "y", "vx", "vy", "omega", "fx", "fy", "torque"};
constexpr std::array<const char*, 3> kTrackedFluid{"fluid_fx", "fluid_fy", "fluid_torque"};

} // namespace lbdem::series
