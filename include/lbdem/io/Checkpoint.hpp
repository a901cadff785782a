// Checkpoint files: everything a run needs to continue (populations, particles with their
// history, pair and bond records, counters), written collectively with parallel HDF5 and read
// back on any rank count. The layout is global and rank-count free: lattice arrays are [ny][nx]
// datasets under /lattice, per-particle tables are sorted by global id under /particles, records
// (pairs, broken bonds) are tables in rank order, and scalars are attributes of /state.
// A file is written as NAME.tmp and renamed by rank 0 once every rank has closed it, so a
// checkpoint on disk is always complete; CheckpointReader refuses anything else with the file name.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "lbdem/io/Snapshot.hpp"

namespace lbdem::io {

class CheckpointWriter {
public:
    /// Opens `file`.tmp collectively (every rank of `comm`).
    CheckpointWriter(MPI_Comm comm, std::filesystem::path file);
    ~CheckpointWriter();
    CheckpointWriter(const CheckpointWriter&) = delete;
    CheckpointWriter& operator=(const CheckpointWriter&) = delete;

    void attribute(const std::string& name, double value);
    void attribute(const std::string& name, std::int64_t value);
    void attribute(const std::string& name, const std::string& value);
    /// /lattice/NAME [ny][nx]: this rank's boxes (a strip, or its blocks), their cells in the
    /// row-major order of the global field.
    void lattice(const std::string& name, const std::vector<double>& local, int ny, int nx,
                 const std::vector<FieldBox>& boxes);
    /// A table; rows of `slab.rows` give each local row's global position.
    void table(const TableSlab& slab);
    /// Closes the file on every rank, then rank 0 renames it into place. Collective.
    void commit();

private:
    MPI_Comm comm_;
    int rank_ = 0;
    std::filesystem::path file_, tmp_;
    std::int64_t fileId_ = -1, stateId_ = -1, latticeId_ = -1;
};

/// Reads a checkpoint on one rank (serial HDF5: every rank reads what it needs).
class CheckpointReader {
public:
    /// Throws std::runtime_error naming the file if it is missing, not HDF5, or not a complete
    /// lbdem checkpoint.
    explicit CheckpointReader(std::filesystem::path file);
    ~CheckpointReader();
    CheckpointReader(const CheckpointReader&) = delete;
    CheckpointReader& operator=(const CheckpointReader&) = delete;

    const std::filesystem::path& file() const { return file_; }
    bool hasAttribute(const std::string& name) const;
    double number(const std::string& name) const;
    std::int64_t integer(const std::string& name) const;
    std::string text(const std::string& name) const;
    bool has(const std::string& path) const; // e.g. "particles/x" or "lattice"
    /// The extent of dataset `path` in each of its dimensions (without reading it).
    std::vector<std::uint64_t> shape(const std::string& path) const;
    /// The cells of `boxes` in /lattice/NAME, in the row-major order of the global field.
    std::vector<double> lattice(const std::string& name, int ny, int nx,
                                const std::vector<FieldBox>& boxes) const;
    /// A whole 1D (or [rows][width]) column, flattened.
    std::vector<double> f64(const std::string& path) const;
    std::vector<std::int64_t> i64(const std::string& path) const;
    /// The first floating-point dataset holding a NaN or an infinity, as "/path (value k = v)"; empty
    /// if there is none (a checkpoint of a run that went unstable, or a damaged file, has one).
    std::string firstNonFinite() const;

private:
    std::filesystem::path file_;
    std::int64_t fileId_ = -1;
};

/// The keys whose values differ between the scene a checkpoint was written with and this one
/// (both as resolved JSON), as "key (old, new)", leaving out the keys in `mayDiffer` (a trailing
/// dot names a whole section, e.g. "output.").
std::vector<std::string> sceneDifferences(const std::string& written, const std::string& now,
                                          const std::vector<std::string>& mayDiffer);

/// The checkpoint files of an output folder, oldest first (checkpoint_STEP.h5; no .tmp files).
std::vector<std::filesystem::path> listCheckpoints(const std::filesystem::path& dir);
/// The step number in a checkpoint or snapshot file name (-1 if it has none, or one beyond the
/// 1e12 steps a run may have: not a file lbdem wrote).
long stepOfFile(const std::filesystem::path& file);
/// The first checkpoint_STEP.h5 or snapshot_STEP.h5 in `dir` whose STEP is beyond 1e12 (or a
/// long), with what is wrong, for a refusal; empty if there is none.
std::string stepNameOutOfRange(const std::filesystem::path& dir);

} // namespace lbdem::io
