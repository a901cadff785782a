#include "lbdem/io/Snapshot.hpp"

#include "Hdf5Util.hpp"
#include "lbdem/io/Checkpoint.hpp"
#include "lbdem/io/OutputFolder.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <tuple>

namespace lbdem::io {

namespace fs = std::filesystem;

void writeFileAtomically(const fs::path& path, const std::string& text) {
    const fs::path tmp = path.string() + ".tmp";
    recordOutput(path.parent_path(), {path.filename().string(), tmp.filename().string()});
    {
        std::ofstream out(tmp, std::ios::trunc);
        if (!out) throw OutputError("cannot create " + tmp.string());
        out << text;
        out.flush();
        if (!out) throw OutputError("cannot write " + tmp.string() + " (disk full?)");
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw OutputError("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
}

using namespace h5;

SnapshotWriter::SnapshotWriter(MPI_Comm comm, fs::path dir) : comm_(comm), dir_(std::move(dir)) {
    MPI_Comm_rank(comm_, &rank_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); // errors become OutputError, not stack dumps
}

void SnapshotWriter::writeTables(const fs::path& target, const std::vector<TableSlab>& tables,
                                 const SnapshotMeta& m) {
    const fs::path tmp = target.string() + ".tmp";
    if (rank_ == 0) recordOutput(target.parent_path(), {target.filename().string(), tmp.filename().string()});
    {
        Handle file{createCollective(comm_, tmp, m), H5Fclose};
        for (const auto& t : tables) writeTable(file.id, t, tmp);
        if (H5Fflush(file.id, H5F_SCOPE_GLOBAL) < 0) throw OutputError("HDF5 error flushing " + tmp.string());
    }
    MPI_Barrier(comm_);
    int ok = 1;
    if (rank_ == 0) {
        std::error_code ec;
        fs::rename(tmp, target, ec);
        ok = ec ? 0 : 1;
    }
    MPI_Bcast(&ok, 1, MPI_INT, 0, comm_);
    if (!ok) throw OutputError("cannot rename " + tmp.string() + " to " + target.string());
}

SnapshotWriter::Entry SnapshotWriter::entry(double time, const std::string& h5, const SnapshotMeta& m,
                                            const std::vector<FieldSlab>& fields,
                                            const std::vector<TableSlab>& tables) {
    Entry e{time, h5, {}, m.nx, m.ny, m.dx, -1, -1, {}, {}, m.nz};
    for (const auto& f : fields) e.fields.push_back(f.name);
    for (const auto& t : tables) {
        auto& cols = t.group == "particles" ? e.particleColumns : e.bondColumns;
        (t.group == "particles" ? e.particles : e.bonds) = t.globalRows;
        for (const auto& c : t.columns)
            if (c.width == 1) cols.push_back(c.name);
    }
    return e;
}

void SnapshotWriter::adopt(long lastStep, double dt, const SnapshotMeta& m,
                           const std::vector<FieldSlab>& fields, const std::vector<TableSlab>& tables) {
    if (rank_ != 0) return;
    std::vector<std::pair<long, std::string>> found;
    std::error_code ec;
    for (const auto& f : fs::directory_iterator(dir_, ec)) {
        const std::string name = f.path().filename().string();
        if (name.rfind("snapshot_", 0) != 0) continue;
        const long step = stepOfFile(f.path()); // snapshot_STEP.h5 only (not .tmp, not _unstable)
        if (step >= 0 && step <= lastStep) found.emplace_back(step, name);
    }
    std::sort(found.begin(), found.end());
    for (const auto& [step, name] : found) {
        written_.push_back(entry(static_cast<double>(step) * dt, name, m, fields, tables));
    }
}

fs::path SnapshotWriter::write(const SnapshotMeta& m, const std::vector<FieldSlab>& fields,
                               const std::vector<TableSlab>& tables, const std::string& tag) {
    std::ostringstream name;
    name << "snapshot_" << std::setw(8) << std::setfill('0') << m.step << tag;
    const fs::path h5 = dir_ / (name.str() + ".h5");
    const fs::path tmp = dir_ / (name.str() + ".h5.tmp");
    if (rank_ == 0) {
        std::vector<std::string> names{h5.filename().string(), tmp.filename().string(), name.str() + ".xmf",
                                       name.str() + ".xmf.tmp"};
        if (tag.empty())
            for (const char* s : {"series.xmf", "particles.xmf", "bonds.xmf"})
                names.insert(names.end(), {s, std::string(s) + ".tmp"});
        recordOutput(dir_, names);
    }
    {
        Handle file{createCollective(comm_, tmp, m), H5Fclose};
        attribute(file.id, "dx", H5T_NATIVE_DOUBLE, &m.dx, tmp);
        attribute(file.id, "dt", H5T_NATIVE_DOUBLE, &m.dt, tmp);
        for (const auto& t : tables) writeTable(file.id, t, tmp);
        if (fields.empty()) {
            if (H5Fflush(file.id, H5F_SCOPE_GLOBAL) < 0)
                throw OutputError("HDF5 error flushing " + tmp.string());
        }
        Handle group{fields.empty()
                         ? H5I_INVALID_HID
                         : check(H5Gcreate2(file.id, "fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                                 "creating /fields", tmp),
                     H5Gclose};
        if (!fields.empty()) {
            attribute(group.id, "time", H5T_NATIVE_DOUBLE, &m.time, tmp);
            attribute(group.id, "step", H5T_NATIVE_LONG, &m.step, tmp);
            attribute(group.id, "dx", H5T_NATIVE_DOUBLE, &m.dx, tmp);
            attribute(group.id, "dt", H5T_NATIVE_DOUBLE, &m.dt, tmp);
            // [ny][nx], or [nz][ny][nx] in 3D
            const int rank = m.nz > 1 ? 3 : 2;
            const hsize_t dims2[2] = {static_cast<hsize_t>(m.ny), static_cast<hsize_t>(m.nx)};
            const hsize_t dims3[3] = {static_cast<hsize_t>(m.nz), static_cast<hsize_t>(m.ny),
                                      static_cast<hsize_t>(m.nx)};
            const hsize_t* dims = rank == 3 ? dims3 : dims2;
            Handle dxpl{check(H5Pcreate(H5P_DATASET_XFER), "creating a transfer list", tmp), H5Pclose};
            H5Pset_dxpl_mpio(dxpl.id, H5FD_MPIO_COLLECTIVE);
            for (const auto& f : fields) {
                Handle fileSpace{check(H5Screate_simple(rank, dims, nullptr), "making a dataspace", tmp),
                                 H5Sclose};
                Handle set{check(H5Dcreate2(group.id, f.name.c_str(), H5T_NATIVE_DOUBLE, fileSpace.id,
                                            H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                                 "creating /fields/" + f.name, tmp),
                           H5Dclose};
                stringAttribute(set.id, "units", f.units, tmp);
                Handle memSpace{check(selectBoxes(fileSpace.id, m.boxes), "making a dataspace", tmp),
                                H5Sclose};
                const double none = 0.0; // a rank with no cells still takes part, with a valid buffer
                if (H5Dwrite(set.id, H5T_NATIVE_DOUBLE, memSpace.id, fileSpace.id, dxpl.id,
                             f.data->empty() ? &none : f.data->data()) < 0)
                    throw OutputError("HDF5 error writing /fields/" + f.name + " to " + tmp.string() +
                                      " (disk full?)");
            }
            if (H5Fflush(file.id, H5F_SCOPE_GLOBAL) < 0)
                throw OutputError("HDF5 error flushing " + tmp.string());
        }
    }
    MPI_Barrier(comm_);
    const Entry e = entry(m.time, h5.filename().string(), m, fields, tables);
    if (tag.empty()) written_.push_back(e);
    int ok = 1;
    std::string err;
    if (rank_ == 0) {
        try {
            std::error_code ec;
            fs::rename(tmp, h5, ec);
            if (ec) throw OutputError("cannot rename " + tmp.string() + ": " + ec.message());
            const std::string head = "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
                                     "<Xdmf Version=\"2.0\">\n  <Domain>\n";
            std::string one = head;
            if (!e.fields.empty()) one += xdmfGrid(e, "    ");
            if (e.particles >= 0) one += xdmfParticles(e, "    ");
            if (e.bonds >= 0) one += xdmfBonds(e, "    ");
            writeFileAtomically(dir_ / (name.str() + ".xmf"), one + "  </Domain>\n</Xdmf>\n");
            if (tag.empty()) { // a tagged file stays out of the time series
                // one temporal collection per kind of grid (ParaView opens each as a time series)
                auto collection = [&](const char* file, auto grid, auto has) {
                    if (!has(e)) return;
                    std::string series =
                        head +
                        "    <Grid Name=\"series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
                    for (const auto& w : written_)
                        if (has(w)) series += (this->*grid)(w, "      ");
                    series += "    </Grid>\n  </Domain>\n</Xdmf>\n";
                    writeFileAtomically(dir_ / file, series);
                };
                collection("series.xmf", &SnapshotWriter::xdmfGrid,
                           [](const Entry& x) { return !x.fields.empty(); });
                collection("particles.xmf", &SnapshotWriter::xdmfParticles,
                           [](const Entry& x) { return x.particles >= 0; });
                collection("bonds.xmf", &SnapshotWriter::xdmfBonds,
                           [](const Entry& x) { return x.bonds >= 0; });
            }
        } catch (const std::exception& ex) {
            ok = 0;
            err = ex.what();
        }
    }
    MPI_Bcast(&ok, 1, MPI_INT, 0, comm_);
    if (!ok) throw OutputError(rank_ == 0 ? err : "output failed on rank 0");
    return h5;
}

std::string SnapshotWriter::xdmfGrid(const Entry& e, const std::string& in) const {
    std::ostringstream s;
    s << std::setprecision(12);
    // A mesh one node thick in z (3DCoRectMesh, z y x order), not a 2DCoRectMesh: ParaView 5.11's
    // XDMF reader selects a 2-D mesh's vector with the component count written over the x count
    // (vtkXdmfHeavyData::ReadAttribute: an HDF5 error, no vector) and lays a 2-D mesh in its y-z
    // plane, away from the grains. A 3-D mesh wants every attribute of rank 3 (a [ny][nx] item is
    // read as ny values without a message), so each [ny][nx] dataset is named as it is stored and
    // shaped 1 x ny x nx by the function "$0"; the velocity is the function JOIN of ux and uy, no
    // dataset of its own. All of it is XDMF 2 (the Xdmf library VisIt's reader is built on too).
    // 3D: the datasets are [nz][ny][nx] and the mesh is nz nodes deep, its first node at dx/2 in z
    // too; the velocity joins uz as its third component
    const bool deep = e.nz > 1;
    const std::string plane = (deep ? std::to_string(e.nz) + " " : std::string()) + std::to_string(e.ny) +
                              " " + std::to_string(e.nx);
    const std::string mesh = deep ? plane : "1 " + plane;
    s << in << "<Grid Name=\"fluid\" GridType=\"Uniform\">\n"
      << in << "  <Time Value=\"" << e.time << "\" />\n"
      << in << "  <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" << mesh << "\" />\n"
      << in << "  <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
      << in << "    <DataItem Format=\"XML\" NumberType=\"Float\" Precision=\"8\" Dimensions=\"3\">"
      << (deep ? 0.5 * e.dx : 0.0) << " " << 0.5 * e.dx << " " << 0.5 * e.dx << "</DataItem>\n"
      << in << "    <DataItem Format=\"XML\" NumberType=\"Float\" Precision=\"8\" Dimensions=\"3\">" << e.dx
      << " " << e.dx << " " << e.dx << "</DataItem>\n"
      << in << "  </Geometry>\n";
    auto item = [&](const std::string& f) {
        return in + "      <DataItem Format=\"HDF\" NumberType=\"Float\" Precision=\"8\" Dimensions=\"" +
               plane + "\">" + e.h5 + ":/fields/" + f + "</DataItem>\n";
    };
    auto attribute = [&](const std::string& name, const char* type, const std::string& function,
                         const std::string& dims, const std::vector<std::string>& fields) {
        s << in << "  <Attribute Name=\"" << name << "\" AttributeType=\"" << type << "\" Center=\"Node\">\n"
          << in << "    <DataItem ItemType=\"Function\" Function=\"" << function << "\" Dimensions=\"" << dims
          << "\">\n";
        for (const auto& f : fields) s << item(f);
        s << in << "    </DataItem>\n" << in << "  </Attribute>\n";
    };
    for (const auto& f : e.fields) attribute(f, "Scalar", "$0", mesh, {f});
    auto has = [&](const char* f) {
        return std::find(e.fields.begin(), e.fields.end(), f) != e.fields.end();
    };
    if (deep && has("ux") && has("uy") && has("uz"))
        attribute("velocity", "Vector", "JOIN($0, $1, $2)", mesh + " 3", {"ux", "uy", "uz"});
    else if (has("ux") && has("uy"))
        attribute("velocity", "Vector", "JOIN($0, $1, 0*$1)", mesh + " 3", {"ux", "uy"});
    s << in << "</Grid>\n";
    return s.str();
}

} // namespace lbdem::io

namespace lbdem::io {

std::string SnapshotWriter::xdmfParticles(const Entry& e, const std::string& in) const {
    std::ostringstream s;
    s << std::setprecision(12);
    const std::string n = std::to_string(e.particles);
    auto item = [&](const std::string& f, const char* type) {
        return in + "    <DataItem Format=\"HDF\" NumberType=\"" + type + "\" Precision=\"8\" Dimensions=\"" +
               n + "\">" + e.h5 + ":/particles/" + f + "</DataItem>\n";
    };
    s << in << "<Grid Name=\"particles\" GridType=\"Uniform\">\n"
      << in << "  <Time Value=\"" << e.time
      << "\" />\n"
      // one vertex a row of the table, in row order (no connectivity: it depends on no id value)
      << in << "  <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
      << "\" NodesPerElement=\"1\" />\n"
      << in << "  <Geometry GeometryType=\"X_Y\">\n"
      << item("x", "Float") << item("y", "Float") << in << "  </Geometry>\n";
    for (const auto& c : e.particleColumns) {
        if (c == "x" || c == "y") continue;
        const bool integer = c == "id" || c == "eroded" || c == "rank" || c == "kind";
        s << in << "  <Attribute Name=\"" << c << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
          << item(c, integer ? "Int" : "Float") << in << "  </Attribute>\n";
    }
    // vectors of three components from the table's x and y columns: velocity, total and fluid force
    auto has = [&](const char* c) {
        return std::find(e.particleColumns.begin(), e.particleColumns.end(), c) != e.particleColumns.end();
    };
    for (const auto& [name, cx, cy] : {std::tuple{"velocity", "vx", "vy"}, std::tuple{"force", "fx", "fy"},
                                       std::tuple{"fluid_force", "hfx", "hfy"}}) {
        if (std::string(name) != "velocity" && !(has(cx) && has(cy))) continue;
        s << in << "  <Attribute Name=\"" << name << "\" AttributeType=\"Vector\" Center=\"Node\">\n"
          << in << "    <DataItem ItemType=\"Function\" Function=\"JOIN($0, $1, 0*$1)\" Dimensions=\"" << n
          << " 3\">\n"
          << "  " << item(cx, "Float") << "  " << item(cy, "Float") << in << "    </DataItem>\n"
          << in << "  </Attribute>\n";
    }
    s << in << "</Grid>\n";
    return s.str();
}

std::string SnapshotWriter::xdmfBonds(const Entry& e, const std::string& in) const {
    std::ostringstream s;
    s << std::setprecision(12);
    const std::string nb = std::to_string(e.bonds), np = std::to_string(std::max(0L, e.particles));
    s << in << "<Grid Name=\"bonds\" GridType=\"Uniform\">\n"
      << in << "  <Time Value=\"" << e.time << "\" />\n"
      << in << "  <Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"" << nb
      << "\">\n"
      << in << "    <DataItem Format=\"HDF\" NumberType=\"Int\" Precision=\"8\" Dimensions=\"" << nb
      << " 2\">" << e.h5 << ":/bonds/nodes</DataItem>\n"
      << in << "  </Topology>\n"
      << in << "  <Geometry GeometryType=\"X_Y\">\n";
    for (const char* c : {"x", "y"})
        s << in << "    <DataItem Format=\"HDF\" NumberType=\"Float\" Precision=\"8\" Dimensions=\"" << np
          << "\">" << e.h5 << ":/particles/" << c << "</DataItem>\n";
    s << in << "  </Geometry>\n";
    for (const auto& c : e.bondColumns) {
        const bool integer = c == "i" || c == "j" || c == "intact";
        s << in << "  <Attribute Name=\"" << c << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
          << in << "    <DataItem Format=\"HDF\" NumberType=\"" << (integer ? "Int" : "Float")
          << "\" Precision=\"8\" Dimensions=\"" << nb << "\">" << e.h5 << ":/bonds/" << c << "</DataItem>\n"
          << in << "  </Attribute>\n";
    }
    s << in << "</Grid>\n";
    return s.str();
}

namespace {
template <class T> bool readColumn(hid_t group, const char* name, hid_t type, std::vector<T>& out, long n) {
    if (H5Lexists(group, name, H5P_DEFAULT) <= 0) return false;
    Handle set{H5Dopen2(group, name, H5P_DEFAULT), H5Dclose};
    if (set.id < 0) return false;
    Handle space{H5Dget_space(set.id), H5Sclose};
    if (H5Sget_simple_extent_npoints(space.id) != n) return false;
    out.resize(static_cast<std::size_t>(n));
    return H5Dread(set.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) >= 0;
}
} // namespace

ParticleTable readParticleTable(const fs::path& file) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    if (!fs::exists(file)) throw std::runtime_error(file.string() + ": no such file");
    Handle f{H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
    if (f.id < 0)
        throw std::runtime_error(file.string() + ": not a readable HDF5 file (truncated or corrupt?)");
    if (H5Lexists(f.id, "particles", H5P_DEFAULT) <= 0)
        throw std::runtime_error(file.string() + ": has no /particles group (not an lbdem bed or snapshot)");
    Handle g{H5Gopen2(f.id, "particles", H5P_DEFAULT), H5Gclose};
    Handle x{H5Dopen2(g.id, "x", H5P_DEFAULT), H5Dclose};
    if (x.id < 0) throw std::runtime_error(file.string() + ": /particles/x is missing");
    Handle space{H5Dget_space(x.id), H5Sclose};
    const long n = static_cast<long>(H5Sget_simple_extent_npoints(space.id));
    ParticleTable t;
    for (auto [name, col] : {std::pair{"x", &t.x}, std::pair{"y", &t.y}, std::pair{"r", &t.r}})
        if (!readColumn(g.id, name, H5T_NATIVE_DOUBLE, *col, n))
            throw std::runtime_error(file.string() + ": /particles/" + name +
                                     " is missing, unreadable or not " + std::to_string(n) + " rows long");
    if (!readColumn(g.id, "id", H5T_NATIVE_INT64, t.id, n))
        throw std::runtime_error(file.string() + ": /particles/id is missing or unreadable");
    for (auto [name, col] : {std::pair{"vx", &t.vx}, std::pair{"vy", &t.vy}, std::pair{"omega", &t.omega}})
        if (!readColumn(g.id, name, H5T_NATIVE_DOUBLE, *col, n))
            col->assign(static_cast<std::size_t>(n), 0.0);
    if (!readColumn(g.id, "kind", H5T_NATIVE_INT64, t.kind, n)) t.kind.assign(static_cast<std::size_t>(n), 0);
    return t;
}

} // namespace lbdem::io
