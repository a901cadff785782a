// Checkpoints: a part of Simulation. Writes DIR/checkpoint_STEP.h5 (collective, through .tmp and a
// rename; the newest checkpoint.keep kept) from this rank's engines and the run's counters, checks a
// --restart file before anything is written, and restores its state on any rank count, bitwise
// (src/sim/Checkpoints.cpp says why). The Simulation hands it its Engines at each call.
#pragma once

#include <filesystem>
#include <vector>

#include "lbdem/decomposition/Comm.hpp"
#include "lbdem/io/Checkpoint.hpp"
#include "lbdem/sim/Config.hpp"
#include "lbdem/sim/RunState.hpp"

namespace lbdem {

class Checkpoints {
public:
    /// `outDir`: where write() puts its files (empty: the run writes none).
    Checkpoints(const Config& config, const Comm& comm, std::filesystem::path outDir);

    /// --restart, before anything is written (collective): the file readable, written by this scene
    /// (any rank count; only run length, output, checkpoint, balance, decomposition and watchdog
    /// keys may differ) and every value in it finite. Returns the step it was written at. Throws
    /// SceneError naming the file and what does not match.
    long validate(const std::filesystem::path& file) const;
    /// Writes the checkpoint of step e.counters->step (collective); returns the file.
    std::filesystem::path write(const Engines& e) const;
    /// The state of `file` into the engines and the counters (collective; SceneError naming the file
    /// and the quantity when it does not fit this scene). Returns the step.
    long restore(const std::filesystem::path& file, const Engines& e) const;

private:
    void check(const io::CheckpointReader& r) const;
    // the parts of a checkpoint: the populations and the map's bookkeeping; the particles' state;
    // the pair records and broken bonds; then the oldest files removed
    void writeLattice(io::CheckpointWriter& w, const Engines& e) const;
    void writeParticles(io::CheckpointWriter& w, const Engines& e) const;
    void writePairs(io::CheckpointWriter& w, const Engines& e) const;
    void rotate() const;
    void restoreParticles(const io::CheckpointReader& r, const Engines& e) const;
    /// The cumulative covered (or refilled) mass per cell, row-major over the field boxes, and back.
    void couplingMassPlane(const Engines& e, bool refilled, std::vector<double>& plane) const;
    std::vector<double> couplingMassCells(const Engines& e, std::size_t block,
                                          const std::vector<double>& plane) const;

    const Config& config_;
    const Comm& comm_;
    std::filesystem::path outDir_;
};

} // namespace lbdem
