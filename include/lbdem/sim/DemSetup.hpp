// DemSetup: what a scene asks of the particles, read and checked once. Keys of the [particles],
// [particles.generate], [[particles.grain]], [contact], [bonds] and [dem] sections are read here and
// nowhere else. The particle list is global (every rank reads the same list and keeps its own).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "lbdem/core/Scene.hpp"
#include "lbdem/dem/ParticleSystem.hpp"

namespace lbdem {

struct DemSetup {
    bool enabled = false;
    std::vector<dem::ParticleSpec> particles;   // global, ids 0..N-1
    std::string source;                         // "grains", "csv", "bed", "generate"
    std::string inputFile;                      // particles.file (csv, bed), or ""
    double density = 0;                         // kg/m^3
    double fluidDensity = 0;                    // for buoyancy (reduced gravity)
    std::array<double, 2> gravity{0, -9.81};    // as given, m/s^2
    std::array<double, 2> reducedGravity{0, 0}; // g (1 - rho_f / rho_s)
    double erosionThreshold = 2e-5;             // J/m
    dem::LawParams laws;
    dem::WallSpec walls;
    double rmin = 0, rmax = 0;
    double skin = 0;                            // m
    double ghostRange = 0;                      // m
    double dtAsked = 0;                         // s, the step dem.dt or dem.dt_fraction asks for
    double dt = 0, dtCritical = 0, dtLimit = 0; // s: dt, the DEM step, set by resolveTimeSteps
    double kMax = 0, mMin = 0;
    std::string kMaxFrom;
    double trimHeight = -1;          // m, bed trimming at the end of a preparation run (< 0: none)
    long checkBondsEvery = 0;        // steps (0: never; Debug builds: every step)
    double stopKineticEnergy = -1;   // J/m: end the run early below this (settling), < 0: never
    double stopAfter = 0;            // s: not before this time
    std::string bedOutput;           // file name in the output folder for the prepared bed ("" none)
    std::vector<std::int64_t> track; // output.track: particles whose state goes to series.csv

    std::string summary() const;
};

/// Reads the particle sections (domain size from the [domain] section). Throws SceneError.
DemSetup readDemSetup(const Scene& scene, double length, double height, double fluidDensity);

} // namespace lbdem
