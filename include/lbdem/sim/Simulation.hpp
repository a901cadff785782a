// Simulation: a scene assembled into a running solver on this rank's blocks (a strip is one
// full-height block; decomposition.kind = "metis" gives METIS blocks), and the step written out in
// order: one step function per scene kind (fluid, particles, coupled), whatever the decomposition.
#pragma once

#include <mpi.h>

#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lbdem/core/Scene.hpp"
#include "lbdem/core/Timer.hpp"
#include "lbdem/decomposition/BlockPartition.hpp"
#include "lbdem/decomposition/BlockRefill.hpp"
#include "lbdem/decomposition/Comm.hpp"
#include "lbdem/decomposition/LatticeBlocks.hpp"
#include "lbdem/decomposition/ParticleExchange.hpp"
#include "lbdem/decomposition/Partitioner.hpp"
#include "lbdem/lbm/FluidLattice.hpp"
#include "lbdem/sim/Balance.hpp"
#include "lbdem/sim/Checkpoints.hpp"
#include "lbdem/sim/Config.hpp"
#include "lbdem/sim/DemSetup.hpp"
#include "lbdem/sim/FluidSetup.hpp"
#include "lbdem/sim/Output.hpp"
#include "lbdem/sim/Plugins.hpp"
#include "lbdem/sim/RunState.hpp"
#include "lbdem/sim/Watchdog.hpp"

namespace lbdem::coupling {
class SolidCoupling;
struct CouplingStats;
} // namespace lbdem::coupling

namespace lbdem {

class Simulation {
public:
    Simulation(MPI_Comm comm, const Scene& scene, RunOptions options);
    ~Simulation();

    const FluidSetup& setup() const { return setup_; }
    const DemSetup& demSetup() const { return dem_; }
    bool hasFluid() const { return setup_.fluid; }
    bool hasParticles() const { return static_cast<bool>(particles_); }
    dem::ParticleSystem& particles() { return *particles_; }
    /// What the run will do, for the log and --check.
    std::string summary() const;
    /// The same for scripts (--check --json): run.json's resolved scene, ranks, decomposition and
    /// derived quantities, with the memory estimate of --check.
    io::JsonObject describe();
    /// The log's line on the decomposition: strips or blocks per rank, halo bytes per step.
    std::string decompositionSummary() const;
    /// The decomposition: this rank's blocks and their owners.
    const BlockLayout& blocks() const { return *blockLayout_; }
    /// Lattice cells this rank updates per step.
    double localCells() const;
    long step() const { return counters_.step; }
    double time() const { return counters_.step * setup_.dt; }

    /// Initial state: still fluid at the reference density with the scene's initial velocity,
    /// or the given function of global cell (x, y) in SI units (density kg/m^3, velocity m/s).
    using InitialState = std::function<void(double x, double y, double& rho, double& ux, double& uy)>;
    void initialise(const InitialState& state = {});
    /// Instead of initialise(): the state of a checkpoint (RunOptions::restart or `file`), written
    /// by this scene on any rank count. Throws SceneError naming the file and what does not match.
    void restore(const std::filesystem::path& file);
    /// Writes DIR/checkpoint_STEP.h5 (collective; through .tmp and a rename) and keeps the newest
    /// checkpoint.keep of them. Returns the file.
    std::filesystem::path writeCheckpoint();

    /// Advances one step: the fluid (halo start, boundaries, interior, halo finish, edges), then
    /// the particles (kick-drift, neighbour build or ghost update, pair forces, reactions, sums, kick).
    /// `observed` = false: nothing reads the lattice or the solid map before the next advance(),
    /// so a coupled step may begin the next one (its map and link fills, during this step's
    /// kernel; coupling.fill_ahead); the particles are read as always. The same bits either way.
    void advance(bool observed = true);
    /// Diagnostics of the particles, the same at every rank count: total kinetic energy (J/m),
    /// intact bonds, eroded count and eroded mass fraction.
    struct ParticleDiagnostics {
        double kinetic = 0, erodedMassFraction = 0, maxOverlap = 0;
        long intactBonds = 0, brokenBonds = 0, eroded = 0;
    };
    ParticleDiagnostics particleDiagnostics();
    /// Checks the bond bookkeeping across ranks (every bond counted once, as intact or broken, and
    /// the key checksum unchanged). Throws std::logic_error naming what differs.
    void checkBonds();
    long totalBonds() const { return counters_.bonds; }
    long neighbourBuilds() const { return counters_.neighbourBuilds; }
    const StageTimers& timers() const { return timers_; }
    /// This rank's solid-map counters (links now, discs moved so far, ...); null without coupling.
    const coupling::CouplingStats* couplingStats() const;
    long substeps() const { return config_.time.substeps; }
    /// Runs to the scene's end with diagnostics and output: the loop over the step and the run's
    /// plug-ins (Plugins.hpp); returns the statistics.
    RunStats run();

    // What the run loop's plug-ins call (Plugins.hpp); collective unless said otherwise.
    const Config& config() const { return config_; }
    const Comm& comm() const { return mpi_; }
    /// Does the run write files (an output folder: snapshots, series, checkpoints)?
    bool hasOutputFolder() const { return output_.enabled(); }
    /// A snapshot of the state (settled: not after advance(false)); returns the file.
    std::filesystem::path writeSnapshot(const std::string& tag = "");
    /// A series.csv row (its checks too: the fluid's health, the mass drift, the particles).
    void writeSeriesRow();
    /// A track.csv row (output.track_interval): the tracked grains' values, nothing global.
    void writeTrackRow();
    /// The watchdog's reduction (every watchdog.every_steps steps): throws UnstableRun on a trip.
    void checkWatchdog();
    /// Every balance.every_steps steps (Balance): true with the weights of a better partition in `stats`.
    bool checkBalance(RunStats& stats);
    /// The particle diagnostics of the last series row (no reduction).
    const ParticleDiagnostics& lastDiagnostics() const { return lastDiagnostics_; }

    /// Global field in SI units, row-major [ny][nx], on rank 0 (empty elsewhere):
    /// "rho" (kg/m^3), "ux", "uy" (m/s), "pressure" (Pa, gauge).
    std::vector<double> gather(const std::string& field);
    /// Total fluid mass per metre of thickness (kg/m), the same at every rank count.
    double totalMass();

private:
    /// The memory a rank will need (an estimate from the cells and grains, before allocating).
    double estimatedBytesPerRank(double* cells = nullptr, double* grains = nullptr) const;
    /// Refuses a scene whose ranks on a node need more than 90 % of its available memory (collective).
    void checkMemory() const;
    void localFields();
    /// run.json with its status, the statistics (at the end) and the run loop's plug-ins.
    void writeRunJson(const std::string& status, const RunStats* stats, const Plugins* plugins = nullptr);
    /// The run's end: its statistics, the bond check, the bed, the final mass, run.json.
    void finish(RunStats& stats, double start, long firstStep, const Plugins& plugins);
    /// The view of this rank's engines and the counters the parts read and write.
    Engines engines();
    void checkHealth(double maxLatticeSpeed);
    void advanceParticles(double time);
    // the decomposition and the lattice's steps (SimulationLattice.cpp)
    /// The partitioner and the blocks it makes (a SceneError names decomposition.block).
    void buildDecomposition(const Scene& scene);
    void buildLattice();
    void advanceCoupled(bool ahead);
    /// Throws std::logic_error if the last step began the next one (advance(false)): what reads
    /// the lattice or the map must follow an observed step.
    void requireSettled(const char* what) const;
    /// The covered and refilled mass so far (lattice units), summed in the strips' order.
    void couplingMass(double& covered, double& refilled);
    /// The largest lattice speed of this rank's cells and the global cell where it is reached
    /// (NaN at the first non-finite one).
    double localMaxSpeed(int& gx, int& gy) const;
    bool localFinite() const;
    std::size_t fluidBytes() const;
    void neighbourBuild();
    void initialiseParticles();
    void checkParticles();
    /// This rank's work since the last check, by the partitioner's unit.
    Balance::Work balanceWork();
    /// The first owned particle that is non-finite or outside the domain (-1: none). Local.
    int findBadParticle() const;
    /// After UnstableRun: snapshot_STEP_unstable.h5 beside the good ones (best effort).
    void writeUnstableSnapshot();
    /// The series.csv values of output.track (every rank gets them; the owner fills them in).
    std::vector<double> trackedState();

    MPI_Comm comm_;
    Comm mpi_; // the collective operations on comm_
    int rank_ = 0, ranks_ = 1;
    Config config_;     // the scene, read once
    FluidSetup& setup_; // config_.fluid
    DemSetup& dem_;     // config_.dem
    Watchdog watchdog_; // the checks of the state (checkWatchdog probes this rank's)
    Balance balance_;   // the load balance (balanceWork gives it this rank's work)
    RunOptions options_;
    Output output_;           // the files: folder, snapshots, series.csv, run.json, the bed
    Checkpoints checkpoints_; // checkpoint files, the restart check and restore
    std::unique_ptr<Partitioner>
        partitioner_; // strips or METIS (buildDecomposition: the one place that asks)
    std::unique_ptr<BlockLayout> blockLayout_;     // the blocks it made
    std::unique_ptr<LatticeBlocks<D2Q9>> lattice_; // this rank's blocks of the fluid (null: no fluid)
    std::vector<double> haloBytes_;                // sent per step, by rank
    std::unique_ptr<dem::ParticleSystem> particles_;
    std::unique_ptr<ParticleExchange> exchange_;
    std::vector<std::unique_ptr<coupling::SolidCoupling>> blockCouplings_; // one per block
    std::unique_ptr<BlockRefill> blockRefill_;
    std::vector<BlockLoads> blockLoads_;
    std::vector<const BlockRefill::Cells*> refillEdge_, refillGhost_;
    mutable std::unique_ptr<coupling::CouplingStats> blockStats_; // the blocks' counters, summed
    RunCounters counters_; // step, initial mass, totals: what a checkpoint carries besides the engines
    ParticleDiagnostics lastDiagnostics_; // of the last series row (the progress line)
    bool restarted_ = false;
    bool aheadAllowed_ = false; // coupling.fill_ahead on strips with ordinary stores
    bool aheadPending_ = false; // the last step made this step's map and some of its link fills
    StageTimers timers_;
    std::vector<double> rho_, ux_, uy_, p_;
};

} // namespace lbdem
