// How a run is asked for (RunOptions) and what it reports (RunStats); the state the parts of a
// Simulation read and write (Output: snapshots, the bed; Checkpoints:
// write and restore): this rank's engines, by pointer into the Simulation that owns them, and the
// run's counters. A part holds none of it; the Simulation hands it a view at each call.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "lbdem/core/Timer.hpp"
#include "lbdem/decomposition/BlockPartition.hpp"
#include "lbdem/decomposition/Partitioner.hpp"
#include "lbdem/io/Snapshot.hpp"

namespace lbdem {

template <class L> class LatticeBlocks;
struct D2Q9;
class ParticleExchange;
namespace dem {
class ParticleSystem;
}
namespace coupling {
class SolidCoupling;
}

struct RunOptions {
    std::filesystem::path outDir; // empty: no files at all (tests)
    bool overwrite = false;
    std::filesystem::path restart; // a checkpoint file to continue from (empty: start afresh)
    // the partition made on these measured costs of the partitioner's units (strips: columns; METIS:
    // blocks; empty: the first partition's weights) and shares per rank (measured speeds; empty: equal)
    std::vector<double> unitWeights, rankShares;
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
    // the partition should be rebalanced: continue from lastCheckpoint with these unit weights
    bool rebalance = false;
    std::vector<double> unitWeights, rankShares;
    double imbalance = 0.0, predictedImbalance = 0.0; // measured now; expected on the new partition
    StageTimers timers;                               // this rank
};

/// The run's counters: what a checkpoint carries besides the engines' state.
struct RunCounters {
    long step = 0;
    double massInitial = 0;        // the fluid's mass at step 0 (kg/m)
    long particles = 0, bonds = 0; // in the whole scene (bonds: made at the start)
    long neighbourBuilds = 0;
    double particleMass = 0;        // of all grains (kg/m)
    std::uint64_t bondChecksum = 0; // of the bond keys at the start (checkBonds)
};

/// This rank's engines (null where the scene has none) and the counters.
struct Engines {
    int rank = 0;
    const Partitioner* partitioner = nullptr; // what made the blocks (run.json describes them through it)
    const BlockLayout* blocks = nullptr;
    LatticeBlocks<D2Q9>* lattice = nullptr; // no fluid, or --check
    dem::ParticleSystem* particles = nullptr;
    ParticleExchange* exchange = nullptr;
    const std::vector<std::unique_ptr<coupling::SolidCoupling>>* couplings = nullptr; // one per block
    RunCounters* counters = nullptr;

    /// This rank's part of the global fields: its blocks.
    std::vector<io::FieldBox> fieldBoxes() const {
        std::vector<io::FieldBox> boxes;
        for (int id : blocks->owned(rank)) {
            const BlockFrame f = blocks->frame(id);
            boxes.push_back({f.x0, f.y0, f.nx, f.ny});
        }
        return boxes;
    }
};

} // namespace lbdem
