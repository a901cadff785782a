// Config: a scene resolved once into typed settings, before anything is built. readFluidSetup and
// readDemSetup read the physics; readConfig reads the rest ([coupling], [checkpoint], [watchdog],
// [balance], [decomposition]), resolves every time step in one place (resolveTimeSteps) and refuses
// the keys nobody read. Nothing reads the scene after this.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "lbdem/core/Scene.hpp"
#include "lbdem/sim/DemSetup.hpp"
#include "lbdem/sim/FluidSetup.hpp"
#include "lbdem/sim/TimeSteps.hpp"

namespace lbdem {

struct CouplingSetup {
    double hydraulicRatio = 0.8;              // coupling.hydraulic_radius, R_h / r
    double remapTolerance = 1e-2;             // coupling.remap_tolerance, lattice cells
    std::string refill = "extrapolated";      // coupling.refill: uncovered cells, see SolidCoupling::Refill
    bool fillAhead = true;                    // coupling.fill_ahead: next step's fills during the kernel
    std::vector<std::array<double, 3>> rings; // coupling.ring: x, y, r (m)
    bool periodicParticles = false;           // the lattice wraps in x (the particles do not)
};

struct CheckpointSetup { // every k steps, every T wall-minutes, at the end, and on a stop signal
    long everySteps = 0;
    double everyMinutes = 30.0;
    int keep = 2;
    bool atEnd = false;
};

struct WatchdogSetup {
    long everySteps = 50;
    double maxMach = 0.7, maxOverlap = 0.5, maxMassDrift = 0.05;
    bool closedDomain = true; // no inlet or outlet: the mass-drift check applies
};

struct BalanceSetup {
    long everySteps = 0; // 0: never
    double threshold = 1.1;
};

struct DecompositionSetup {
    std::string kind = "strips"; // decomposition.kind: "strips" or "metis" (buildDecomposition reads it)
    int block = 0;               // decomposition.block, cells (0: chosen from the lattice and the ranks)
    double grainCost = 400.0;    // decomposition.grain_cost, cell updates per grain and lattice step
};

struct Config {
    std::string sceneName;
    FluidSetup fluid;
    DemSetup dem;
    TimeSteps time;
    bool coupled = false; // fluid and particles
    CouplingSetup coupling;
    CheckpointSetup checkpoint;
    WatchdogSetup watchdog;
    BalanceSetup balance;
    DecompositionSetup decomposition;
    std::string resolvedScene; // the scene with every default filled in (JSON), for run.json
};

/// Reads and checks the whole scene (throws SceneError naming the file, the key, the value and
/// the allowed range).
Config readConfig(const Scene& scene);

} // namespace lbdem
