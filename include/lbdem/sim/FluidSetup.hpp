// FluidSetup: what a scene asks of the fluid, read and checked once (SI in, lattice derived).
// Every scene key of the fluid, boundary, run and output sections is read here and nowhere else.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "lbdem/core/Scene.hpp"
#include "lbdem/core/Units.hpp"
#include "lbdem/lbm/Boundary.hpp"
#include "lbdem/lbm/Collision.hpp"

namespace lbdem {

struct OutputSetup {
    bool enabled = true;
    long snapshotEvery = 0; // steps; 0: first and last only
    long seriesEvery = 1;   // steps (the scene default is 1/100 of the run)
    long trackEvery = 0;    // steps between track.csv rows (output.track); 0: tracked values in series.csv
    std::vector<std::string> fields{"rho", "ux", "uy"};
};

struct FluidSetup {
    bool fluid = true;             // false: the scene has no [fluid] section (particles only)
    int nx = 0, ny = 0;            // global lattice
    double length = 0, height = 0; // as resolved: nx dx, ny dx (m)
    double dx = 0, dt = 0;
    std::string dtFrom = "the DEM step: dem.dt or dem.dt_fraction x dt_crit"; // what sets dt, for messages
    double density = 0, viscosity = 0;
    double tau = 0, nuLattice = 0;
    CollisionParams collision;
    StoreMode stores = StoreMode::Auto; // fluid.stores: how the update writes (no result depends on it)
    BoundarySpec boundaries;
    std::array<double, 2> initialVelocity{0, 0}; // m/s
    double maxBoundarySpeed = 0;                 // m/s, the largest inlet (peak) or wall speed
    double mach = 0;                             // of maxBoundarySpeed and the initial velocity
    double machLimit = 0.3, machWarn = 0.2;
    long steps = 0;
    double endTime = 0;
    OutputSetup output;

    UnitConverter units() const { return UnitConverter(dx, dt, density); }
    /// Human-readable derived quantities (for --check and the start of a run).
    std::string summary(int ranks, std::size_t bytesPerRank) const;
};

/// Reads the [domain], [fluid], [boundary], [run] and [output] sections. Throws SceneError.
/// Without a [fluid] section only [domain] is read (fluid = false, dt = 0) and the caller sets dt
/// and calls readRunSetup. `withRun = false` defers [run] and [output] in any case.
FluidSetup readFluidSetup(const Scene& scene, bool withRun = true);
/// Reads [run] and [output] with the step s.dt.
void readRunSetup(const Scene& scene, FluidSetup& s);

} // namespace lbdem
