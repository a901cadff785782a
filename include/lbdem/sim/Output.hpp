// Output: a part of Simulation, the files of a run in its output folder.
//   the folder     prepared before anything is written (a new folder, --overwrite of lbdem's own
//                  files only, or the checkpoint's folder a restart continues in), collectively, so
//                  a refusal ends every rank alike
//   snapshots      snapshot_STEP.h5 of the fields (SI units) and the particle and bond tables,
//                  collective HDF5 writes that assemble the global picture, with the XDMF series
//   series.csv     one row per output.series_every steps (the values: Simulation's diagnostics)
//   run.json       what was run, how, and how it went (rank 0, written atomically)
//   the bed        a prepared bed (particles.bed_output): the grains at rest, renumbered, no bonds
// Without an output folder (RunOptions::outDir empty, or output.enabled = false) it writes nothing.
// The Simulation hands it its Engines at each call.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "lbdem/decomposition/Comm.hpp"
#include "lbdem/io/Series.hpp"
#include "lbdem/io/Snapshot.hpp"
#include "lbdem/sim/Config.hpp"
#include "lbdem/sim/RunState.hpp"

namespace lbdem::coupling {
struct CouplingStats;
}

namespace lbdem {

class Output {
public:
    Output(const Config& config, const Comm& comm, const RunOptions& options);

    /// The output folder (collective), before anything is written: refused (io::OutputError for the
    /// file system, SceneError for the request) without writing. `restartStep` >= 0: a restart from
    /// that step, which keeps the earlier series rows up to it.
    void open(long restartStep);
    /// Files are written (an output folder is open).
    bool enabled() const { return static_cast<bool>(snapshots_); }
    /// series.csv's header, by the groups of src/sim/SeriesColumns.hpp (the tracked grains' values
    /// too, unless output.track_interval gives them a file of their own).
    std::vector<std::string> seriesColumns() const;
    /// track.csv's header (output.track_interval > 0): time, step and the tracked grains' values.
    std::vector<std::string> trackColumns() const;

    /// The global fields, this rank's part (SI units, row-major over Engines::fieldBoxes()).
    struct Fields {
        const std::vector<double>*rho, *ux, *uy, *pressure;
    };
    /// snapshot_STEP<tag>.h5 (collective); a tag keeps it out of the XDMF series. Returns the file.
    std::filesystem::path snapshot(const Engines& e, const Fields& f, const std::string& tag = "");
    /// After a restart from `file`: recorded for run.json, and in the checkpoint's own folder the
    /// snapshots up to this step stay in the XDMF series.
    void restarted(const Engines& e, const std::filesystem::path& file);
    void seriesRow(const std::vector<double>& row); // rank 0 writes
    void trackRow(const std::vector<double>& row);  // rank 0 writes
    void closeSeries();
    /// particles.bed_output: the grains at rest, centres above particles.trim_height removed,
    /// renumbered 0..N-1 in the order of their old ids (collective).
    void bed(const Engines& e);
    /// What run.json reports besides the scene and the engines.
    struct RunFacts {
        std::vector<double> haloBytes;                     // sent per step, by rank
        const coupling::CouplingStats* coupling = nullptr; // rank 0's solid-map counters
        double estimatedBytesPerRank = 0.0;                // --check: no lattice to measure
        std::vector<std::pair<std::string, long>> plugins; // the run loop's plug-ins and their intervals
    };
    /// The run as set up (run.json and --check --json): the resolved scene, the ranks and the
    /// decomposition, the halo bytes and the derived quantities.
    io::JsonObject describe(const Engines& e, const RunFacts& facts) const;
    /// run.json (rank 0, atomically): status "running", "completed", "interrupted", "rebalancing" or
    /// "unstable"; `stats` at the end of a run.
    void runJson(const std::string& status, const Engines& e, const RunFacts& facts, const RunStats* stats);

private:
    std::vector<io::TableSlab> particleTables(const Engines& e);
    void addTracked(std::vector<std::string>& cols) const; // p<id>_x, ... of output.track

    const Config& config_;
    const Comm& comm_;
    const RunOptions& options_;
    std::unique_ptr<io::SnapshotWriter> snapshots_;
    io::SeriesWriter series_;
    io::SeriesWriter track_;  // output.track_interval > 0
    bool continuing_ = false; // restarted into the checkpoint's own folder
    std::filesystem::path restartedFrom_;
    long restartStep_ = -1;
    // scratch for the particle and bond tables
    std::vector<std::int64_t> pId_, pRank_, pEroded_, pKind_, bRows_, bI_, bJ_, bIntact_, bNodes_;
    std::vector<double> pX_, pY_, pR_, pVx_, pVy_, pW_, pFx_, pFy_, pT_, bFn_, bFs_;
    std::vector<double> pHx_, pHy_; // hydrodynamic force in snapshots (coupled runs)
};

} // namespace lbdem
