#include "lbdem/io/Checkpoint.hpp"
#include "lbdem/core/Version.hpp"
#include "lbdem/io/OutputFolder.hpp"
#include <cmath>
#include <nlohmann/json.hpp>

#include <hdf5.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <regex>
#include <stdexcept>
#include <type_traits>

#include "Hdf5Util.hpp"

namespace lbdem::io {

namespace fs = std::filesystem;
using namespace h5;
static_assert(std::is_same_v<hid_t, std::int64_t>, "hid_t is a 64-bit id from HDF5 1.10 on");

namespace {
constexpr const char* kFormat = "lbdem checkpoint 1";
constexpr const char* kContent =
    "lbdem checkpoint: the state to continue from with --restart (populations in lattice units, "
    "grains with their contact history, bonds, counters); not a view: open series.xmf, particles.xmf "
    "or snapshot_STEP.xmf in ParaView, or read it in Python with lbdem.read_checkpoint";
} // namespace

CheckpointWriter::CheckpointWriter(MPI_Comm comm, fs::path file)
    : comm_(comm), file_(std::move(file)), tmp_(file_.string() + ".tmp") {
    MPI_Comm_rank(comm_, &rank_);
    if (rank_ == 0) recordOutput(file_.parent_path(), {file_.filename().string(), tmp_.filename().string()});
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    Handle fapl{check(H5Pcreate(H5P_FILE_ACCESS), "creating a property list", tmp_), H5Pclose};
    H5Pset_fapl_mpio(fapl.id, comm_, MPI_INFO_NULL);
    fileId_ = check(H5Fcreate(tmp_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.id), "creating the file", tmp_);
    stateId_ =
        check(H5Gcreate2(fileId_, "state", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "creating /state", tmp_);
    stringAttribute(fileId_, "lbdem_version", versionText(), tmp_);
    // says what the file is to whoever opens it (h5dump -A, HDFView): no XDMF names a checkpoint
    stringAttribute(fileId_, "content", kContent, tmp_);
}

CheckpointWriter::~CheckpointWriter() {
    if (std::uncaught_exceptions() > 0) return; // an error: collective closes could hang (Hdf5Util.hpp)
    if (latticeId_ >= 0) H5Gclose(latticeId_);
    if (stateId_ >= 0) H5Gclose(stateId_);
    if (fileId_ >= 0) H5Fclose(fileId_);
}

void CheckpointWriter::attribute(const std::string& name, double value) {
    h5::attribute(stateId_, name.c_str(), H5T_NATIVE_DOUBLE, &value, tmp_);
}
void CheckpointWriter::attribute(const std::string& name, std::int64_t value) {
    h5::attribute(stateId_, name.c_str(), H5T_NATIVE_INT64, &value, tmp_);
}
void CheckpointWriter::attribute(const std::string& name, const std::string& value) {
    stringAttribute(stateId_, name.c_str(), value, tmp_);
}

void CheckpointWriter::lattice(const std::string& name, const std::vector<double>& local, int ny, int nx,
                               const std::vector<FieldBox>& boxes) {
    if (latticeId_ < 0)
        latticeId_ = check(H5Gcreate2(fileId_, "lattice", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                           "creating /lattice", tmp_);
    const hsize_t dims[2] = {static_cast<hsize_t>(ny), static_cast<hsize_t>(nx)};
    Handle dxpl{check(H5Pcreate(H5P_DATASET_XFER), "creating a transfer list", tmp_), H5Pclose};
    H5Pset_dxpl_mpio(dxpl.id, H5FD_MPIO_COLLECTIVE);
    Handle fileSpace{check(H5Screate_simple(2, dims, nullptr), "making a dataspace", tmp_), H5Sclose};
    Handle set{check(H5Dcreate2(latticeId_, name.c_str(), H5T_IEEE_F64LE, fileSpace.id, H5P_DEFAULT,
                                H5P_DEFAULT, H5P_DEFAULT),
                     "creating /lattice/" + name, tmp_),
               H5Dclose};
    Handle memSpace{check(selectBoxes(fileSpace.id, boxes), "making a dataspace", tmp_), H5Sclose};
    const double none = 0.0;
    if (H5Dwrite(set.id, H5T_NATIVE_DOUBLE, memSpace.id, fileSpace.id, dxpl.id,
                 local.empty() ? &none : local.data()) < 0)
        throw OutputError("HDF5 error writing /lattice/" + name + " to " + tmp_.string() + " (disk full?)");
}

void CheckpointWriter::table(const TableSlab& slab) {
    writeTable(fileId_, slab, tmp_);
}

void CheckpointWriter::commit() {
    // the format tag last: a file without it was not finished
    stringAttribute(stateId_, "format", kFormat, tmp_);
    if (H5Fflush(fileId_, H5F_SCOPE_GLOBAL) < 0)
        throw OutputError("HDF5 error flushing " + tmp_.string() + " (disk full?)");
    if (latticeId_ >= 0) H5Gclose(latticeId_);
    H5Gclose(stateId_);
    const herr_t closed = H5Fclose(fileId_);
    latticeId_ = stateId_ = fileId_ = -1;
    int ok = closed >= 0 ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &ok, 1, MPI_INT, MPI_MIN, comm_);
    if (!ok) throw OutputError("HDF5 error closing " + tmp_.string() + " (disk full?)");
    std::string err;
    if (rank_ == 0) {
        std::error_code ec;
        fs::rename(tmp_, file_, ec);
        if (ec) {
            ok = 0;
            err = "cannot rename " + tmp_.string() + " to " + file_.string() + ": " + ec.message();
        }
    }
    MPI_Bcast(&ok, 1, MPI_INT, 0, comm_);
    if (!ok) throw OutputError(rank_ == 0 ? err : "checkpoint rename failed on rank 0");
}

CheckpointReader::CheckpointReader(fs::path file) : file_(std::move(file)) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    if (!fs::exists(file_)) throw std::runtime_error(file_.string() + ": no such checkpoint file");
    fileId_ = H5Fopen(file_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (fileId_ < 0)
        throw std::runtime_error(file_.string() + ": not a readable HDF5 file (truncated or corrupt?)");
    if (!hasAttribute("format") || text("format") != kFormat)
        throw std::runtime_error(file_.string() +
                                 ": not a complete lbdem checkpoint (no /state format tag '" +
                                 std::string(kFormat) + "')");
}

CheckpointReader::~CheckpointReader() {
    if (fileId_ >= 0) H5Fclose(fileId_);
}

bool CheckpointReader::has(const std::string& path) const {
    // every link on the way must exist (H5Lexists does not look past a missing group)
    std::size_t pos = 0;
    while (true) {
        const std::size_t next = path.find('/', pos);
        const std::string head = path.substr(0, next);
        if (H5Lexists(fileId_, head.c_str(), H5P_DEFAULT) <= 0) return false;
        if (next == std::string::npos) return true;
        pos = next + 1;
    }
}

bool CheckpointReader::hasAttribute(const std::string& name) const {
    return has("state") && H5Aexists_by_name(fileId_, "state", name.c_str(), H5P_DEFAULT) > 0;
}

namespace {
[[noreturn]] void missing(const fs::path& f, const std::string& what) {
    throw std::runtime_error(f.string() + ": " + what +
                             " is missing or unreadable (not a complete lbdem checkpoint)");
}
} // namespace

double CheckpointReader::number(const std::string& name) const {
    double v = 0;
    Handle a{hasAttribute(name) ? H5Aopen_by_name(fileId_, "state", name.c_str(), H5P_DEFAULT, H5P_DEFAULT)
                                : -1,
             H5Aclose};
    if (a.id < 0 || H5Aread(a.id, H5T_NATIVE_DOUBLE, &v) < 0) missing(file_, "/state attribute " + name);
    return v;
}

std::int64_t CheckpointReader::integer(const std::string& name) const {
    std::int64_t v = 0;
    Handle a{hasAttribute(name) ? H5Aopen_by_name(fileId_, "state", name.c_str(), H5P_DEFAULT, H5P_DEFAULT)
                                : -1,
             H5Aclose};
    if (a.id < 0 || H5Aread(a.id, H5T_NATIVE_INT64, &v) < 0) missing(file_, "/state attribute " + name);
    return v;
}

std::string CheckpointReader::text(const std::string& name) const {
    Handle a{hasAttribute(name) ? H5Aopen_by_name(fileId_, "state", name.c_str(), H5P_DEFAULT, H5P_DEFAULT)
                                : -1,
             H5Aclose};
    if (a.id < 0) missing(file_, "/state attribute " + name);
    Handle type{H5Aget_type(a.id), H5Tclose};
    const std::size_t n = H5Tget_size(type.id);
    std::string s(n, '\0');
    if (H5Aread(a.id, type.id, s.data()) < 0) missing(file_, "/state attribute " + name);
    s.resize(std::strlen(s.c_str()));
    return s;
}

std::vector<std::uint64_t> CheckpointReader::shape(const std::string& path) const {
    Handle set{has(path) ? H5Dopen2(fileId_, path.c_str(), H5P_DEFAULT) : -1, H5Dclose};
    if (set.id < 0) missing(file_, "/" + path);
    Handle space{H5Dget_space(set.id), H5Sclose};
    const int rank = H5Sget_simple_extent_ndims(space.id);
    if (rank < 0 || rank > 8) missing(file_, "/" + path);
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (rank > 0 && H5Sget_simple_extent_dims(space.id, dims.data(), nullptr) != rank)
        missing(file_, "/" + path);
    return {dims.begin(), dims.end()};
}

std::vector<double> CheckpointReader::lattice(const std::string& name, int ny, int nx,
                                              const std::vector<FieldBox>& boxes) const {
    const std::string path = "lattice/" + name;
    Handle set{has(path) ? H5Dopen2(fileId_, path.c_str(), H5P_DEFAULT) : -1, H5Dclose};
    if (set.id < 0) missing(file_, "/" + path);
    Handle fileSpace{H5Dget_space(set.id), H5Sclose};
    hsize_t dims[2] = {0, 0};
    if (H5Sget_simple_extent_ndims(fileSpace.id) != 2 ||
        H5Sget_simple_extent_dims(fileSpace.id, dims, nullptr) != 2 || dims[0] != static_cast<hsize_t>(ny) ||
        dims[1] != static_cast<hsize_t>(nx))
        throw std::runtime_error(file_.string() + ": /" + path + " is not " + std::to_string(ny) + " x " +
                                 std::to_string(nx) + " (a checkpoint of another lattice)");
    Handle memSpace{selectBoxes(fileSpace.id, boxes), H5Sclose};
    std::size_t cells = 0;
    for (const FieldBox& b : boxes) cells += static_cast<std::size_t>(b.nx) * static_cast<std::size_t>(b.ny);
    std::vector<double> out(std::max<std::size_t>(cells, 1));
    if (H5Dread(set.id, H5T_NATIVE_DOUBLE, memSpace.id, fileSpace.id, H5P_DEFAULT, out.data()) < 0)
        missing(file_, "/" + path);
    out.resize(cells);
    for (std::size_t k = 0; k < out.size(); ++k)
        if (!std::isfinite(out[k]))
            throw std::runtime_error(file_.string() + ": /" + path + " holds a non-finite value (" +
                                     std::to_string(out[k]) + ", value " + std::to_string(k) +
                                     " of this rank's cells): the checkpoint of a run "
                                     "that went unstable, or a damaged file; it cannot be continued");
    return out;
}

namespace {
struct FiniteScan {
    std::string found;
};
herr_t scanDataset(hid_t obj, const char* name, const H5O_info_t* info, void* data) {
    auto* scan = static_cast<FiniteScan*>(data);
    if (info->type != H5O_TYPE_DATASET || !scan->found.empty()) return 0;
    Handle set{H5Dopen2(obj, name, H5P_DEFAULT), H5Dclose};
    if (set.id < 0) return 0;
    Handle type{H5Dget_type(set.id), H5Tclose};
    if (H5Tget_class(type.id) != H5T_FLOAT) return 0;
    Handle space{H5Dget_space(set.id), H5Sclose};
    const hssize_t n = H5Sget_simple_extent_npoints(space.id);
    if (n <= 0) return 0;
    std::vector<double> v(static_cast<std::size_t>(n));
    if (H5Dread(set.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) return 0;
    for (std::size_t k = 0; k < v.size(); ++k)
        if (!std::isfinite(v[k])) {
            scan->found =
                "/" + std::string(name) + " (value " + std::to_string(k) + " = " + std::to_string(v[k]) + ")";
            return 1;
        }
    return 0;
}
} // namespace

std::string CheckpointReader::firstNonFinite() const {
    FiniteScan scan;
    H5Ovisit(fileId_, H5_INDEX_NAME, H5_ITER_NATIVE, scanDataset, &scan);
    return scan.found;
}

std::vector<std::string> sceneDifferences(const std::string& written, const std::string& now,
                                          const std::vector<std::string>& mayDiffer) {
    std::vector<std::string> out;
    nlohmann::json a, b;
    try {
        a = nlohmann::json::parse(written);
        b = nlohmann::json::parse(now);
    } catch (const std::exception&) {
        return {"(the checkpoint's scene record is not JSON: not an lbdem checkpoint)"};
    }
    if (!a.is_object() || !b.is_object()) return {"(the checkpoint's scene record is not a table)"};
    auto free = [&](const std::string& k) {
        return std::any_of(mayDiffer.begin(), mayDiffer.end(), [&](const std::string& p) {
            return k == p || (p.back() == '.' && k.rfind(p, 0) == 0);
        });
    };
    auto shown = [](const nlohmann::json& v) {
        std::string t = v.dump();
        return t.size() > 60 ? t.substr(0, 57) + "..." : t;
    };
    for (const auto& [k, v] : a.items()) {
        if (free(k)) continue;
        if (!b.contains(k))
            out.push_back(k + " (" + shown(v) + " in the checkpoint, not in this scene)");
        else if (b[k] != v)
            out.push_back(k + " (" + shown(v) + " in the checkpoint, " + shown(b[k]) + " now)");
    }
    for (const auto& [k, v] : b.items())
        if (!free(k) && !a.contains(k))
            out.push_back(k + " (" + shown(v) + " now, not in the checkpoint's scene)");
    return out;
}

namespace {
template <class T>
std::vector<T> readAll(hid_t file, const fs::path& name, const std::string& path, hid_t type, bool exists) {
    Handle set{exists ? H5Dopen2(file, path.c_str(), H5P_DEFAULT) : -1, H5Dclose};
    if (set.id < 0) missing(name, "/" + path);
    Handle space{H5Dget_space(set.id), H5Sclose};
    std::vector<T> out(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.id)));
    if (!out.empty() && H5Dread(set.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
        missing(name, "/" + path);
    return out;
}
} // namespace

std::vector<double> CheckpointReader::f64(const std::string& path) const {
    return readAll<double>(fileId_, file_, path, H5T_NATIVE_DOUBLE, has(path));
}
std::vector<std::int64_t> CheckpointReader::i64(const std::string& path) const {
    return readAll<std::int64_t>(fileId_, file_, path, H5T_NATIVE_INT64, has(path));
}

namespace {
constexpr long kMaxFileStep = 1000000000000L; // a run has at most 1e12 steps (the key table)

/// The digits of checkpoint_STEP.h5 or snapshot_STEP.h5 ("" if the name is neither).
std::string stepDigits(const fs::path& file) {
    static const std::regex re(R"((?:checkpoint|snapshot)_(\d+)\.h5)");
    std::smatch m;
    const std::string name = file.filename().string();
    if (!std::regex_match(name, m, re)) return {};
    return m[1].str();
}

/// The step of those digits, or -1 beyond the steps a run may have (or beyond a long).
long stepOfDigits(const std::string& d) {
    long step = -1;
    const auto [end, ec] = std::from_chars(d.data(), d.data() + d.size(), step);
    if (ec != std::errc() || end != d.data() + d.size() || step > kMaxFileStep) return -1;
    return step;
}
} // namespace

long stepOfFile(const fs::path& file) {
    const std::string d = stepDigits(file);
    return d.empty() ? -1 : stepOfDigits(d);
}

std::string stepNameOutOfRange(const fs::path& dir) {
    std::error_code ec;
    std::vector<std::string> bad;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string d = stepDigits(e.path());
        if (!d.empty() && stepOfDigits(d) < 0) bad.push_back(e.path().filename().string());
    }
    if (bad.empty()) return {};
    std::sort(bad.begin(), bad.end());
    const std::string d = stepDigits(bad.front());
    return (dir / bad.front()).string() + ": the step number in its name, " +
           (d.size() > 40 ? d.substr(0, 37) + "..." : d) +
           ", is beyond the 1e12 steps a run may have: not a file lbdem wrote" +
           (bad.size() > 1 ? " (" + std::to_string(bad.size()) + " such files)" : "");
}

std::vector<fs::path> listCheckpoints(const fs::path& dir) {
    std::vector<std::pair<long, fs::path>> found;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        if (name.rfind("checkpoint_", 0) != 0) continue;
        const long step = stepOfFile(e.path());
        if (step >= 0) found.emplace_back(step, e.path());
    }
    std::sort(found.begin(), found.end());
    std::vector<fs::path> out;
    for (auto& f : found) out.push_back(f.second);
    return out;
}

} // namespace lbdem::io
