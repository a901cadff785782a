// Collective parallel-HDF5 snapshots of the global fields, one file per output time, with an XDMF
// side file for ParaView and a temporal collection (series.xmf) of all snapshots so far.
// Each rank writes its hyperslabs of every [ny][nx] dataset ([nz][ny][nx] in 3D): one strip
// [0, ny) x [x0, x0 + nx) (a slab), or the union of its blocks. Files are written as NAME.tmp and renamed by
// rank 0 when every rank has closed them.
#pragma once

#include <mpi.h>

#include <cstdint>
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
    std::string name;                // dataset under /fields
    const std::vector<double>* data; // this rank's cells in the row-major order of the global field
    std::string units;
};

/// One column of a table group (/particles, /bonds): `width` values per row (2 for /bonds/nodes).
struct TableColumn {
    std::string name;
    const std::vector<double>* f64 = nullptr; // one of the two
    const std::vector<std::int64_t>* i64 = nullptr;
    std::string units;
    int width = 1;
};

/// A global table written collectively: this rank's rows go to the positions given by `rows`
/// (global ids), so the file is sorted by id whatever the rank count.
struct TableSlab {
    std::string group; // "particles" or "bonds"
    long globalRows = 0;
    const std::vector<std::int64_t>* rows = nullptr;
    std::vector<TableColumn> columns;
};

/// A box of the global lattice: cells [x0, x0 + nx) x [y0, y0 + ny) (x [z0, z0 + nz) in 3D).
struct FieldBox {
    int x0 = 0, y0 = 0, nx = 0, ny = 0;
    int z0 = 0, nz = 1;
};

struct SnapshotMeta {
    double time = 0.0; // s
    long step = 0;
    double dx = 0.0, dt = 0.0;
    int nx = 0, ny = 0;          // global lattice
    int nz = 1;                  // 3D: layers (the datasets are [nz][ny][nx], the mesh nz nodes deep)
    std::vector<FieldBox> boxes; // this rank's part of the fields (disjoint; may be none)
};

class SnapshotWriter {
public:
    SnapshotWriter(MPI_Comm comm, std::filesystem::path dir);
    /// Writes DIR/snapshot_STEP.h5 and .xmf and refreshes DIR/series.xmf (fluid),
    /// particles.xmf and bonds.xmf (tables). Collective.
    /// A non-empty `tag` (e.g. "_unstable") names the file snapshot_STEP<tag>.h5 and leaves it out
    /// of the XDMF series.
    std::filesystem::path write(const SnapshotMeta& meta, const std::vector<FieldSlab>& fields,
                                const std::vector<TableSlab>& tables = {}, const std::string& tag = "");
    /// Writes a single file of tables only (a prepared bed), collectively, through NAME.tmp.
    void writeTables(const std::filesystem::path& file, const std::vector<TableSlab>& tables,
                     const SnapshotMeta& meta);
    int count() const { return static_cast<int>(written_.size()); }
    /// After a restart into the same folder: the snapshots already there up to `lastStep` join the
    /// XDMF series again, described by this scene's `meta` (grid), `fields` and `tables` (rank 0).
    void adopt(long lastStep, double dt, const SnapshotMeta& meta, const std::vector<FieldSlab>& fields,
               const std::vector<TableSlab>& tables);

private:
    struct Entry {
        double time;
        std::string h5;
        std::vector<std::string> fields;
        int nx, ny;
        double dx;
        long particles = -1, bonds = -1; // rows of the tables (-1: none)
        std::vector<std::string> particleColumns, bondColumns;
        int nz = 1; // 3D: layers
    };
    /// What the XDMF files need to know of one snapshot.
    static Entry entry(double time, const std::string& h5, const SnapshotMeta& meta,
                       const std::vector<FieldSlab>& fields, const std::vector<TableSlab>& tables);
    std::string xdmfGrid(const Entry& e, const std::string& indent) const;
    std::string xdmfParticles(const Entry& e, const std::string& indent) const;
    std::string xdmfBonds(const Entry& e, const std::string& indent) const;
    MPI_Comm comm_;
    std::filesystem::path dir_;
    int rank_ = 0;
    std::vector<Entry> written_;
};

/// Reads the /particles table of an lbdem HDF5 file (a bed or any snapshot) on the calling rank.
/// Columns: id, x, y, r (required), kind, vx, vy, omega (optional). Throws std::runtime_error naming
/// the file and what is missing.
struct ParticleTable {
    std::vector<std::int64_t> id, kind;
    std::vector<double> x, y, r, vx, vy, omega;
};
ParticleTable readParticleTable(const std::filesystem::path& file);

/// Writes `text` to `path` through `path.tmp` and a rename (single writer).
void writeFileAtomically(const std::filesystem::path& path, const std::string& text);

} // namespace lbdem::io
