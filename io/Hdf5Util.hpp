// Internal HDF5 helpers shared by the snapshot and checkpoint writers: scoped handles, error
// checks that become OutputError, attributes, the selection of a rank's boxes of a lattice
// field, and the collective writer of id-keyed tables.
#pragma once

#include <hdf5.h>
#include <mpi.h>

#include <cstdint>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "lbdem/core/Version.hpp"
#include "lbdem/io/Snapshot.hpp"

namespace lbdem::io::h5 {

namespace fs = std::filesystem;

// HDF5 handles closed on scope exit; a negative id is an error already reported by check().
// While an error unwinds the stack, nothing is closed: closing a parallel file is collective, and
// the other ranks may be waiting in another collective call (a full disk fails on one rank first);
// the app then ends the job (exit code 4), which releases everything.
struct Handle {
    hid_t id;
    herr_t (*close)(hid_t);
    ~Handle() {
        if (id >= 0 && std::uncaught_exceptions() == 0) close(id);
    }
};

inline hid_t check(hid_t id, const std::string& what, const fs::path& file) {
    if (id < 0) throw OutputError("HDF5 error while " + what + " in " + file.string());
    return id;
}

/// Selects the union of `boxes` in the [ny][nx] file space and makes the memory space for it: one
/// run of values, in the file's row-major order over the union (HDF5 pairs them in that order).
/// A rank without cells selects nothing and still takes part in collective calls.
inline hid_t selectBoxes(hid_t fileSpace, const std::vector<FieldBox>& boxes) {
    H5Sselect_none(fileSpace);
    hsize_t cells = 0;
    const bool deep = H5Sget_simple_extent_ndims(fileSpace) == 3; // [nz][ny][nx]
    for (const FieldBox& b : boxes) {
        if (deep) {
            const hsize_t start[3] = {static_cast<hsize_t>(b.z0), static_cast<hsize_t>(b.y0),
                                      static_cast<hsize_t>(b.x0)};
            const hsize_t count[3] = {static_cast<hsize_t>(b.nz), static_cast<hsize_t>(b.ny),
                                      static_cast<hsize_t>(b.nx)};
            H5Sselect_hyperslab(fileSpace, H5S_SELECT_OR, start, nullptr, count, nullptr);
            cells += count[0] * count[1] * count[2];
            continue;
        }
        const hsize_t start[2] = {static_cast<hsize_t>(b.y0), static_cast<hsize_t>(b.x0)};
        const hsize_t count[2] = {static_cast<hsize_t>(b.ny), static_cast<hsize_t>(b.nx)};
        H5Sselect_hyperslab(fileSpace, H5S_SELECT_OR, start, nullptr, count, nullptr);
        cells += count[0] * count[1];
    }
    const hsize_t n[1] = {cells > 0 ? cells : 1};
    const hid_t mem = H5Screate_simple(1, n, nullptr);
    if (cells == 0) H5Sselect_none(mem);
    return mem;
}

inline void attribute(hid_t obj, const char* name, hid_t type, const void* value, const fs::path& file) {
    Handle space{check(H5Screate(H5S_SCALAR), "making an attribute space", file), H5Sclose};
    Handle attr{
        check(H5Acreate2(obj, name, type, space.id, H5P_DEFAULT, H5P_DEFAULT), "creating an attribute", file),
        H5Aclose};
    if (H5Awrite(attr.id, type, value) < 0)
        throw OutputError(std::string("HDF5 error writing attribute ") + name);
}

inline void stringAttribute(hid_t obj, const char* name, const std::string& value, const fs::path& file) {
    Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
    H5Tset_size(type.id, value.size() + 1);
    attribute(obj, name, type.id, value.c_str(), file);
}

inline void writeTable(hid_t file, const TableSlab& t, const fs::path& tmp) {
    Handle group{check(H5Gcreate2(file, t.group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                       "creating /" + t.group, tmp),
                 H5Gclose};
    const long rows = t.globalRows;
    attribute(group.id, "count", H5T_NATIVE_LONG, &rows, tmp);
    Handle dxpl{check(H5Pcreate(H5P_DATASET_XFER), "creating a transfer list", tmp), H5Pclose};
    H5Pset_dxpl_mpio(dxpl.id, H5FD_MPIO_COLLECTIVE);
    const std::size_t n = t.rows->size();
    for (const auto& c : t.columns) {
        const hsize_t dims[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(c.width)};
        const int rank = c.width == 1 ? 1 : 2;
        Handle fileSpace{check(H5Screate_simple(rank, dims, nullptr), "making a dataspace", tmp), H5Sclose};
        const hid_t type = c.f64 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
        Handle set{check(H5Dcreate2(group.id, c.name.c_str(), c.f64 ? H5T_IEEE_F64LE : H5T_STD_I64LE,
                                    fileSpace.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                         "creating /" + t.group + "/" + c.name, tmp),
                   H5Dclose};
        if (!c.units.empty()) stringAttribute(set.id, "units", c.units, tmp);
        if (rows == 0) continue; // an empty table: the dataset alone
        const hsize_t mdims[1] = {static_cast<hsize_t>(n * static_cast<std::size_t>(c.width))};
        Handle memSpace{check(H5Screate_simple(1, mdims, nullptr), "making a dataspace", tmp), H5Sclose};
        if (n == 0) {
            H5Sselect_none(fileSpace.id);
            H5Sselect_none(memSpace.id);
        } else {
            std::vector<hsize_t> coords;
            coords.reserve(n * static_cast<std::size_t>(c.width) * static_cast<std::size_t>(rank));
            for (std::size_t k = 0; k < n; ++k)
                for (int w = 0; w < c.width; ++w) {
                    coords.push_back(static_cast<hsize_t>((*t.rows)[k]));
                    if (rank == 2) coords.push_back(static_cast<hsize_t>(w));
                }
            H5Sselect_elements(fileSpace.id, H5S_SELECT_SET, n * static_cast<std::size_t>(c.width),
                               coords.data());
        }
        static const std::int64_t none = 0; // HDF5 wants a buffer even for an empty selection
        const void* data = n == 0  ? static_cast<const void*>(&none)
                           : c.f64 ? static_cast<const void*>(c.f64->data())
                                   : static_cast<const void*>(c.i64->data());
        if (H5Dwrite(set.id, type, memSpace.id, fileSpace.id, dxpl.id, data) < 0)
            throw OutputError("HDF5 error writing /" + t.group + "/" + c.name + " to " + tmp.string() +
                              " (disk full?)");
    }
}
/// Creates `tmp` for collective writing by every rank of `comm`, with the time and step attributes.
inline hid_t createCollective(MPI_Comm comm, const fs::path& tmp, const SnapshotMeta& m) {
    Handle fapl{check(H5Pcreate(H5P_FILE_ACCESS), "creating a property list", tmp), H5Pclose};
    H5Pset_fapl_mpio(fapl.id, comm, MPI_INFO_NULL);
    const hid_t file =
        check(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.id), "creating the file", tmp);
    attribute(file, "time", H5T_NATIVE_DOUBLE, &m.time, tmp);
    attribute(file, "step", H5T_NATIVE_LONG, &m.step, tmp);
    stringAttribute(file, "lbdem_version", versionText(), tmp);
    return file;
}

} // namespace lbdem::io::h5
