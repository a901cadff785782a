// The time steps of a scene, set in one place: the run's step dt (the lattice step of a scene with
// a fluid, which its [fluid] keys fix; else the DEM step), the DEM step and the number of DEM
// sub-steps per lattice step (sub-cycling, Feng et al. 2007; coupling.substeps or the fewest that
// keep the DEM step within dem.max_dt_fraction x dt_crit and at most what dem.dt or dem.dt_fraction
// ask). Nothing else writes FluidSetup::dt of a particle-only scene, DemSetup::dt, LawParams::dt.
#pragma once

#include "lbdem/core/Scene.hpp"
#include "lbdem/sim/DemSetup.hpp"
#include "lbdem/sim/FluidSetup.hpp"

namespace lbdem {

struct TimeSteps {
    double dt = 0.0;    // s, the run's step (lattice step, or the DEM step without a fluid)
    double demDt = 0.0; // s, the DEM step (0: no particles)
    long substeps = 1;  // DEM steps per lattice step (coupled scenes)
};

/// Resolves the steps (throws SceneError naming coupling.substeps when it is too few) and writes
/// them into `fluid` and `dem`.
TimeSteps resolveTimeSteps(const Scene& scene, FluidSetup& fluid, DemSetup& dem);

} // namespace lbdem
