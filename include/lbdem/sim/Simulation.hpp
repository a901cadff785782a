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
#include "lbdem/decomposition/StripLayout.hpp"
#include "lbdem/io/Checkpoint.hpp"
#include "lbdem/io/Series.hpp"
#include "lbdem/io/Snapshot.hpp"
#include "lbdem/lbm/FluidLattice.hpp"
#include "lbdem/sim/Balance.hpp"
#include "lbdem/sim/Config.hpp"
#include "lbdem/sim/DemSetup.hpp"
#include "lbdem/sim/FluidSetup.hpp"
#include "lbdem/sim/Watchdog.hpp"

namespace lbdem::coupling {
class SolidCoupling;
struct CouplingStats;
} // namespace lbdem::coupling

namespace lbdem {

struct RunOptions {
    std::filesystem::path outDir; // empty: no files at all (tests)
    bool overwrite = false;
    std::filesystem::path restart;     // a checkpoint file to continue from (empty: start afresh)
    std::vector<double> columnWeights; // strip layout balanced by these column costs (empty: uniform)
    std::vector<double> rankShares;    // and these shares per rank (measured speeds; empty: equal)
    std::vector<double>
        blockWeights;   // METIS blocks weighted by these measured costs (empty: cells and grains)
    int rebalances = 0; // how many times this run has been rebalanced so far
    std::vector<std::string> commandLine;
    bool checkOnly = false; // --check: validate and summarise, allocate no lattice
};

struct RunStats {
    long steps = 0;
    double wallSeconds = 0;
    double mlups = 0; // million lattice updates per second over the whole run, output included
    double massInitial = 0, massFinal = 0; // kg per metre of thickness
    double particleSteps = 0;              // particles x DEM steps
    long demSteps = 0;                     // lattice steps x sub-steps (or the steps of a particle-only run)
    long neighbourBuilds = 0;
    bool stoppedEarly = false; // the settling criterion ended the run
    int stoppedBySignal = 0;   // SIGTERM, SIGINT or SIGUSR1 stopped the run after a checkpoint
    std::filesystem::path lastCheckpoint;
    // the strips should be rebalanced: continue from lastCheckpoint with these column weights
    bool rebalance = false;
    std::vector<double> columnWeights, rankShares, blockWeights;
    double imbalance = 0.0, predictedImbalance = 0.0; // measured now; expected with the new strips
    StageTimers timers;                               // this rank
};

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
    /// The log's line on the decomposition: strips or blocks per rank, halo bytes per step.
    std::string decompositionSummary() const;
    /// The decomposition: this rank's blocks and their owners.
    const BlockLayout& blocks() const { return *blockLayout_; }
    /// Lattice cells this rank updates per step.
    double localCells() const;
    long step() const { return step_; }
    double time() const { return step_ * setup_.dt; }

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
    void advance();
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
    long totalBonds() const { return totalBonds_; }
    long neighbourBuilds() const { return neighbourBuilds_; }
    const StageTimers& timers() const { return timers_; }
    /// This rank's solid-map counters (links now, discs moved so far, ...); null without coupling.
    const coupling::CouplingStats* couplingStats() const;
    long substeps() const { return config_.time.substeps; }
    /// Runs to the scene's end with diagnostics and output; returns the statistics.
    RunStats run();

    /// Global field in SI units, row-major [ny][nx], on rank 0 (empty elsewhere):
    /// "rho" (kg/m^3), "ux", "uy" (m/s), "pressure" (Pa, gauge).
    std::vector<double> gather(const std::string& field);
    /// Total fluid mass per metre of thickness (kg/m), the same at every rank count.
    double totalMass();

private:
    std::vector<std::string> seriesColumns() const; // series.csv header
    /// The memory a rank will need (an estimate from the cells and grains, before allocating).
    double estimatedBytesPerRank(double* cells = nullptr, double* grains = nullptr) const;
    /// Refuses a scene whose ranks on a node need more than 90 % of its available memory (collective).
    void checkMemory() const;
    void localFields();
    std::filesystem::path writeSnapshot(const std::string& tag = "");
    void writeSeriesRow();
    void writeRunJson(const std::string& status, const RunStats* stats);
    void checkHealth(double maxLatticeSpeed);
    void advanceParticles(double time);
    // the decomposition and the lattice's steps (SimulationLattice.cpp)
    /// The blocks: strips from layout_, or METIS blocks (a SceneError names decomposition.block).
    void buildDecomposition(const Scene& scene);
    void buildLattice();
    void advanceCoupled();
    /// The covered and refilled mass so far (lattice units), summed in the strips' order.
    void couplingMass(double& covered, double& refilled);
    /// The cumulative covered (or refilled) mass per cell, row-major over fieldBoxes(), and back.
    void couplingMassPlane(bool refilled, std::vector<double>& plane) const;
    std::vector<double> couplingMassCells(std::size_t block, const std::vector<double>& plane) const;
    /// The largest lattice speed of this rank's cells and the global cell where it is reached
    /// (NaN at the first non-finite one).
    double localMaxSpeed(int& gx, int& gy) const;
    bool localFinite() const;
    std::size_t fluidBytes() const;
    /// This rank's part of the global fields: its blocks.
    std::vector<io::FieldBox> fieldBoxes() const;
    /// Direction i of this rank's populations, in the row-major order of the global field over
    /// fieldBoxes() (checkpoints), and back.
    void populationPlane(int i, std::vector<double>& plane) const;
    void setPopulationPlane(int i, const std::vector<double>& plane);
    void neighbourBuild();
    void initialiseParticles();
    void checkParticles();
    std::vector<io::TableSlab> particleTables();
    void writeBed();
    void restoreParticles(const io::CheckpointReader& r);
    // the parts of a checkpoint (writeCheckpoint): the populations and the map's bookkeeping; the
    // particles' state; the pair records and broken bonds; then the oldest files removed
    void checkpointLattice(io::CheckpointWriter& w);
    void checkpointParticles(io::CheckpointWriter& w);
    void checkpointPairs(io::CheckpointWriter& w);
    void rotateCheckpoints();
    /// Every balance.every_steps steps (collective, Balance): true with the weights of a better
    /// partition in `stats`.
    bool checkBalance(RunStats& stats);
    /// This rank's work since the last check, by global column (strips) or block (METIS).
    Balance::Work balanceWork();
    /// The watchdog's reduction (every watchdog.every_steps steps): throws UnstableRun on a trip.
    void checkWatchdog();
    /// The first owned particle that is non-finite or outside the domain (-1: none). Local.
    int findBadParticle() const;
    /// After UnstableRun: snapshot_STEP_unstable.h5 beside the good ones (best effort).
    void writeUnstableSnapshot();
    /// Throws SceneError naming the checkpoint and the quantity if it was not written by this scene.
    void checkRestart(const io::CheckpointReader& r) const;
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
    StripLayout layout_;
    RunOptions options_;
    std::unique_ptr<BlockLayout> blockLayout_; // strips or METIS blocks
    std::unique_ptr<LatticeBlocks> lattice_;   // this rank's blocks of the fluid (null: no fluid)
    std::vector<double> haloBytes_;            // sent per step, by rank
    std::unique_ptr<dem::ParticleSystem> particles_;
    std::unique_ptr<ParticleExchange> exchange_;
    std::vector<std::unique_ptr<coupling::SolidCoupling>> blockCouplings_; // one per block
    std::unique_ptr<BlockRefill> blockRefill_;
    std::vector<BlockLoads> blockLoads_;
    std::vector<const BlockRefill::Cells*> refillEdge_, refillGhost_;
    mutable std::unique_ptr<coupling::CouplingStats> blockStats_; // the blocks' counters, summed
    long totalParticles_ = 0, totalBonds_ = 0, neighbourBuilds_ = 0;
    double particleMass_ = 0, lastKinetic_ = 0, lastEroded_ = 0;
    long lastIntactBonds_ = 0;
    std::uint64_t bondChecksum_ = 0;
    // output scratch for the particle and bond tables
    std::vector<std::int64_t> pId_, pRank_, pEroded_, pKind_, bRows_, bI_, bJ_, bIntact_, bNodes_;
    std::vector<double> pX_, pY_, pR_, pVx_, pVy_, pW_, pFx_, pFy_, pT_, bFn_, bFs_;
    std::vector<double> pHx_, pHy_; // hydrodynamic force in snapshots (coupled runs)
    std::unique_ptr<io::SnapshotWriter> snapshots_;
    io::SeriesWriter series_;
    StageTimers timers_;
    long step_ = 0;
    double massInitial_ = 0;
    bool restarted_ = false;
    bool continuing_ = false; // restarted into the checkpoint's own folder
    std::filesystem::path restartedFrom_;
    long restartStep_ = -1;
    std::vector<double> rho_, ux_, uy_, p_, columnScratch_;
};

} // namespace lbdem
