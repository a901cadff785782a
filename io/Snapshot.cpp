#include "io/Snapshot.hpp"

#include <hdf5.h>

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace lbdem::io {

namespace fs = std::filesystem;

void writeFileAtomically(const fs::path& path, const std::string& text) {
    const fs::path tmp = path.string() + ".tmp";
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

namespace {
// HDF5 handles closed on scope exit; a negative id is an error already reported by check().
struct Handle {
    hid_t id;
    herr_t (*close)(hid_t);
    ~Handle() {
        if (id >= 0) close(id);
    }
};

hid_t check(hid_t id, const std::string& what, const fs::path& file) {
    if (id < 0) throw OutputError("HDF5 error while " + what + " in " + file.string());
    return id;
}

void attribute(hid_t obj, const char* name, hid_t type, const void* value, const fs::path& file) {
    Handle space{check(H5Screate(H5S_SCALAR), "making an attribute space", file), H5Sclose};
    Handle attr{check(H5Acreate2(obj, name, type, space.id, H5P_DEFAULT, H5P_DEFAULT), "creating an attribute", file),
                H5Aclose};
    if (H5Awrite(attr.id, type, value) < 0) throw OutputError(std::string("HDF5 error writing attribute ") + name);
}

void stringAttribute(hid_t obj, const char* name, const std::string& value, const fs::path& file) {
    Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
    H5Tset_size(type.id, value.size() + 1);
    attribute(obj, name, type.id, value.c_str(), file);
}
}  // namespace

SnapshotWriter::SnapshotWriter(MPI_Comm comm, fs::path dir) : comm_(comm), dir_(std::move(dir)) {
    MPI_Comm_rank(comm_, &rank_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become OutputError, not stack dumps
}

fs::path SnapshotWriter::write(const SnapshotMeta& m, const std::vector<FieldSlab>& fields) {
    std::ostringstream name;
    name << "snapshot_" << std::setw(8) << std::setfill('0') << m.step;
    const fs::path h5 = dir_ / (name.str() + ".h5");
    const fs::path tmp = dir_ / (name.str() + ".h5.tmp");
    {
        Handle fapl{check(H5Pcreate(H5P_FILE_ACCESS), "creating a property list", h5), H5Pclose};
        H5Pset_fapl_mpio(fapl.id, comm_, MPI_INFO_NULL);
        Handle file{check(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.id), "creating the file", tmp),
                    H5Fclose};
        attribute(file.id, "time", H5T_NATIVE_DOUBLE, &m.time, tmp);
        attribute(file.id, "step", H5T_NATIVE_LONG, &m.step, tmp);
        attribute(file.id, "dx", H5T_NATIVE_DOUBLE, &m.dx, tmp);
        attribute(file.id, "dt", H5T_NATIVE_DOUBLE, &m.dt, tmp);
        Handle group{check(H5Gcreate2(file.id, "fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "creating /fields", tmp),
                     H5Gclose};
        attribute(group.id, "time", H5T_NATIVE_DOUBLE, &m.time, tmp);
        attribute(group.id, "step", H5T_NATIVE_LONG, &m.step, tmp);
        attribute(group.id, "dx", H5T_NATIVE_DOUBLE, &m.dx, tmp);
        attribute(group.id, "dt", H5T_NATIVE_DOUBLE, &m.dt, tmp);
        const hsize_t dims[2] = {static_cast<hsize_t>(m.ny), static_cast<hsize_t>(m.nx)};
        const hsize_t start[2] = {0, static_cast<hsize_t>(m.x0)};
        const hsize_t count[2] = {static_cast<hsize_t>(m.ny), static_cast<hsize_t>(m.nxLocal)};
        Handle dxpl{check(H5Pcreate(H5P_DATASET_XFER), "creating a transfer list", tmp), H5Pclose};
        H5Pset_dxpl_mpio(dxpl.id, H5FD_MPIO_COLLECTIVE);
        for (const auto& f : fields) {
            Handle fileSpace{check(H5Screate_simple(2, dims, nullptr), "making a dataspace", tmp), H5Sclose};
            Handle set{check(H5Dcreate2(group.id, f.name.c_str(), H5T_NATIVE_DOUBLE, fileSpace.id, H5P_DEFAULT,
                                        H5P_DEFAULT, H5P_DEFAULT),
                             "creating /fields/" + f.name, tmp),
                       H5Dclose};
            stringAttribute(set.id, "units", f.units, tmp);
            Handle memSpace{check(H5Screate_simple(2, count, nullptr), "making a dataspace", tmp), H5Sclose};
            H5Sselect_hyperslab(fileSpace.id, H5S_SELECT_SET, start, nullptr, count, nullptr);
            if (H5Dwrite(set.id, H5T_NATIVE_DOUBLE, memSpace.id, fileSpace.id, dxpl.id, f.data->data()) < 0)
                throw OutputError("HDF5 error writing /fields/" + f.name + " to " + tmp.string() + " (disk full?)");
        }
        if (H5Fflush(file.id, H5F_SCOPE_GLOBAL) < 0) throw OutputError("HDF5 error flushing " + tmp.string());
    }
    MPI_Barrier(comm_);
    Entry e{m.time, h5.filename().string(), {}, m.nx, m.ny, m.dx};
    for (const auto& f : fields) e.fields.push_back(f.name);
    written_.push_back(e);
    int ok = 1;
    std::string err;
    if (rank_ == 0) {
        try {
            std::error_code ec;
            fs::rename(tmp, h5, ec);
            if (ec) throw OutputError("cannot rename " + tmp.string() + ": " + ec.message());
            const std::string head = "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
                                     "<Xdmf Version=\"2.0\">\n  <Domain>\n";
            writeFileAtomically(dir_ / (name.str() + ".xmf"), head + xdmfGrid(e, "    ") + "  </Domain>\n</Xdmf>\n");
            std::string series = head + "    <Grid Name=\"series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
            for (const auto& w : written_) series += xdmfGrid(w, "      ");
            series += "    </Grid>\n  </Domain>\n</Xdmf>\n";
            writeFileAtomically(dir_ / "series.xmf", series);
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
    const std::string dims = std::to_string(e.ny) + " " + std::to_string(e.nx);
    s << in << "<Grid Name=\"fluid\" GridType=\"Uniform\">\n"
      << in << "  <Time Value=\"" << e.time << "\" />\n"
      << in << "  <Topology TopologyType=\"2DCoRectMesh\" Dimensions=\"" << dims << "\" />\n"
      << in << "  <Geometry GeometryType=\"ORIGIN_DXDY\">\n"
      << in << "    <DataItem Format=\"XML\" Dimensions=\"2\">" << 0.5 * e.dx << " " << 0.5 * e.dx << "</DataItem>\n"
      << in << "    <DataItem Format=\"XML\" Dimensions=\"2\">" << e.dx << " " << e.dx << "</DataItem>\n"
      << in << "  </Geometry>\n";
    auto item = [&](const std::string& f) {
        return in + "    <DataItem Format=\"HDF\" NumberType=\"Float\" Precision=\"8\" Dimensions=\"" + dims + "\">" +
               e.h5 + ":/fields/" + f + "</DataItem>\n";
    };
    bool hasUx = false, hasUy = false;
    for (const auto& f : e.fields) {
        s << in << "  <Attribute Name=\"" << f << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
          << item(f) << in << "  </Attribute>\n";
        hasUx |= f == "ux";
        hasUy |= f == "uy";
    }
    if (hasUx && hasUy) {
        s << in << "  <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
          << in << "    <DataItem ItemType=\"Function\" Function=\"JOIN($0, $1)\" Dimensions=\"" << dims << " 2\">\n"
          << "  " << item("ux") << "  " << item("uy") << in << "    </DataItem>\n"
          << in << "  </Attribute>\n";
    }
    s << in << "</Grid>\n";
    return s.str();
}

}  // namespace lbdem::io
