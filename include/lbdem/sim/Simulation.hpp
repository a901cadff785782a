// Simulation: a scene assembled into a running solver on this rank's strip, and the step
// written out in order. Fluid only for now; particles and coupling plug into step().
#pragma once

#include <mpi.h>

#include <filesystem>
#include <memory>
#include <functional>
#include <string>
#include <vector>

#include "decomposition/LatticeHalo.hpp"
#include "decomposition/StripLayout.hpp"
#include "io/Series.hpp"
#include "io/Snapshot.hpp"
#include "lbdem/core/Scene.hpp"
#include "lbdem/core/Timer.hpp"
#include "lbdem/lbm/FluidLattice.hpp"
#include "lbdem/sim/FluidSetup.hpp"

namespace lbdem {

struct RunOptions {
    std::filesystem::path outDir;  // empty: no files at all (tests)
    bool overwrite = false;
    std::vector<std::string> commandLine;
};

/// A run that went unstable (non-finite or out-of-range values): exit code 3.
class UnstableRun : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct RunStats {
    long steps = 0;
    double wallSeconds = 0;
    double mlups = 0;          // million lattice updates per second over the whole run, output included
    double massInitial = 0, massFinal = 0;  // kg per metre of thickness
    StageTimers timers;        // this rank
};

class Simulation {
public:
    Simulation(MPI_Comm comm, const Scene& scene, RunOptions options);
    ~Simulation();

    const FluidSetup& setup() const { return setup_; }
    const StripLayout& layout() const { return layout_; }
    FluidLattice& fluid() { return *fluid_; }
    long step() const { return step_; }
    double time() const { return step_ * setup_.dt; }

    /// Initial state: still fluid at the reference density with the scene's initial velocity,
    /// or the given function of global cell (x, y) in SI units (density kg/m^3, velocity m/s).
    using InitialState = std::function<void(double x, double y, double& rho, double& ux, double& uy)>;
    void initialise(const InitialState& state = {});

    /// Advances one step: halo start, boundaries, interior, halo finish, edges.
    void advance();
    /// Runs to the scene's end with diagnostics and output; returns the statistics.
    RunStats run();

    /// Global field in SI units, row-major [ny][nx], on rank 0 (empty elsewhere):
    /// "rho" (kg/m^3), "ux", "uy" (m/s), "pressure" (Pa, gauge).
    std::vector<double> gather(const std::string& field);
    /// Total fluid mass per metre of thickness (kg/m), the same at every rank count.
    double totalMass();

private:
    void localFields();
    void writeSnapshot();
    void writeSeriesRow();
    void writeRunJson(const std::string& status, const RunStats* stats);
    void checkHealth(double maxLatticeSpeed);

    MPI_Comm comm_;
    int rank_ = 0, ranks_ = 1;
    std::string sceneName_;
    std::string resolvedScene_;
    FluidSetup setup_;
    StripLayout layout_;
    RunOptions options_;
    std::unique_ptr<FluidLattice> fluid_;
    std::unique_ptr<LatticeHalo> halo_;
    std::unique_ptr<io::SnapshotWriter> snapshots_;
    io::SeriesWriter series_;
    StageTimers timers_;
    long step_ = 0;
    double massInitial_ = 0;
    std::vector<double> rho_, ux_, uy_, p_, columnScratch_;
};

}  // namespace lbdem
