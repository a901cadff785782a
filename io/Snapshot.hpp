// Collective parallel-HDF5 snapshots of the global fields, one file per output time, with an XDMF
// side file for ParaView and a temporal collection (series.xmf) of all snapshots so far.
// Each rank writes its hyperslab [0, ny) x [x0, x0 + nxLocal) of every [ny][nx] dataset. Files
// are written as NAME.tmp and renamed by rank 0 when every rank has closed them.
#pragma once

#include <mpi.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace lbdem::io {

/// HDF5 or file-system failure while writing output (full disk, permissions): exit code 4.
class OutputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct FieldSlab {
    std::string name;           // dataset under /fields
    const std::vector<double>* data;  // local row-major [ny][nxLocal]
    std::string units;
};

struct SnapshotMeta {
    double time = 0.0;  // s
    long step = 0;
    double dx = 0.0, dt = 0.0;
    int nx = 0, ny = 0;  // global lattice
    int x0 = 0, nxLocal = 0;  // this rank's slab
};

class SnapshotWriter {
public:
    SnapshotWriter(MPI_Comm comm, std::filesystem::path dir);
    /// Writes DIR/snapshot_STEP.h5 and .xmf and refreshes DIR/series.xmf. Collective.
    std::filesystem::path write(const SnapshotMeta& meta, const std::vector<FieldSlab>& fields);
    int count() const { return static_cast<int>(written_.size()); }

private:
    struct Entry {
        double time;
        std::string h5;
        std::vector<std::string> fields;
        int nx, ny;
        double dx;
    };
    std::string xdmfGrid(const Entry& e, const std::string& indent) const;
    MPI_Comm comm_;
    std::filesystem::path dir_;
    int rank_ = 0;
    std::vector<Entry> written_;
};

/// Writes `text` to `path` through `path.tmp` and a rename (single writer).
void writeFileAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace lbdem::io
