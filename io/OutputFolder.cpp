#include "lbdem/io/OutputFolder.hpp"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <stdexcept>

#include "lbdem/io/Snapshot.hpp"

namespace lbdem::io {

namespace fs = std::filesystem;

namespace {

constexpr const char* kManifestHeader =
    "# files lbdem wrote in this folder, one a line; lbdem --overwrite removes these and nothing else";

/// Is `p` equal to `dir` or inside it (after resolving links and dots)?
bool within(const fs::path& dir, const fs::path& p) {
    std::error_code ec;
    const fs::path d = fs::weakly_canonical(fs::absolute(dir, ec), ec);
    const fs::path q = fs::weakly_canonical(fs::absolute(p, ec), ec);
    if (ec) return false;
    auto di = d.begin();
    auto qi = q.begin();
    for (; di != d.end(); ++di, ++qi) {
        if (di->empty()) continue; // a trailing separator
        if (qi == q.end() || *qi != *di) return false;
    }
    return true;
}

bool plainName(const std::string& n) {
    return !n.empty() && n != "." && n != ".." && n.find('/') == std::string::npos &&
           n.find('\0') == std::string::npos;
}

/// Why DIR/run.json is not the record of an lbdem run with a file list (empty: it is).
std::string recordProblem(const fs::path& dir) {
    const fs::path rec = dir / "run.json";
    std::error_code ec;
    const auto st = fs::symlink_status(rec, ec);
    const std::string where = "output folder " + dir.string() + ": ";
    const std::string refuse =
        "; refusing to replace the folder even with --overwrite (remove what you do not need "
        "yourself, or choose another --out)";
    if (!fs::exists(st)) return where + "not an lbdem output folder (it holds no run.json)" + refuse;
    if (fs::is_symlink(st))
        return where + rec.string() + " is a symbolic link, not a record lbdem wrote" + refuse;
    if (!fs::is_regular_file(st)) return where + rec.string() + " is not a file" + refuse;
    std::ifstream in(rec);
    if (!in) return where + "cannot read " + rec.string() + refuse;
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
        return where + rec.string() + " is not an lbdem run record (not JSON: " + std::string(e.what()) +
               ")" + refuse;
    }
    if (!j.is_object() || !j.contains("program") || j["program"] != "lbdem")
        return where + rec.string() + " is not an lbdem run record (no \"program\": \"lbdem\")" + refuse;
    if (!j.contains("manifest") || j["manifest"] != kManifestName)
        return where + rec.string() +
               " was written by an lbdem that kept no list of its files (no \"manifest\": \"" +
               kManifestName + "\")" + refuse;
    const auto ms = fs::symlink_status(dir / kManifestName, ec);
    if (!fs::is_regular_file(ms))
        return where + "its file list " + (dir / kManifestName).string() + " is missing or not a file" +
               refuse;
    return {};
}

std::map<std::string, std::set<std::string>>& cache() {
    static std::map<std::string, std::set<std::string>> c;
    return c;
}

std::string key(const fs::path& dir) {
    std::error_code ec;
    const fs::path a = fs::absolute(dir, ec);
    return (ec ? dir : a).lexically_normal().string();
}

} // namespace

bool isOutputName(const std::string& name) {
    static const std::regex re(
        R"((snapshot_\d+(_unstable)?\.(h5|xmf)|checkpoint_\d+\.h5|series\.(csv|xmf)|track\.csv|particles\.xmf|bonds\.xmf|run\.json|lbdem_files\.txt)(\.tmp|\.part)?)");
    return std::regex_match(name, re);
}

std::vector<std::string> readManifest(const fs::path& dir) {
    std::vector<std::string> names;
    std::ifstream in(dir / kManifestName);
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        names.push_back(line);
    }
    return names;
}

bool isRecorded(const fs::path& dir, const std::string& name) {
    const auto names = readManifest(dir);
    return std::find(names.begin(), names.end(), name) != names.end();
}

FolderPlan planOutputFolder(const FolderRequest& req) {
    FolderPlan plan;
    const fs::path& dir = req.dir;
    std::error_code ec;
    if (dir.empty()) {
        plan.problem = "--out '': the output folder name is empty; give a folder, e.g. --out runs/test";
        return plan;
    }
    const auto st = fs::symlink_status(dir, ec);
    if (fs::is_symlink(st)) {
        const fs::path target = fs::read_symlink(dir, ec);
        plan.problem = "output folder " + dir.string() + " is a symbolic link (to " + target.string() +
                       "): lbdem writes only into a real folder and never replaces a link; pass --out " +
                       (dir.parent_path() / target).lexically_normal().string() + " if that is meant";
        return plan;
    }
    if (!fs::exists(st)) {
        // created with its parents: the nearest existing ancestor must be a folder we may write in
        fs::path up = fs::absolute(dir, ec).parent_path();
        while (up.has_relative_path() && !fs::exists(up, ec)) up = up.parent_path();
        if (!fs::is_directory(up, ec))
            plan.problem = "cannot create the output folder " + dir.string() + ": " + up.string() +
                           " is a file, not a folder; choose another with --out";
        else if (::access(up.c_str(), W_OK | X_OK) != 0)
            plan.problem = "cannot create the output folder " + dir.string() + ": " + up.string() +
                           " is not writable; choose another with --out";
        return plan;
    }
    if (!fs::is_directory(st)) {
        plan.problem =
            "output folder " + dir.string() + " exists and is not a folder; choose another with --out";
        return plan;
    }
    plan.exists = true;
    if (fs::is_empty(dir, ec)) return plan;
    if (within(dir, fs::current_path(ec))) {
        plan.problem = "output folder " + dir.string() +
                       " is the current folder (or holds it) and is not empty; lbdem never replaces it, even "
                       "with --overwrite: choose a new folder with --out";
        return plan;
    }
    if (!req.overwrite) {
        plan.problem =
            "output folder " + dir.string() + " exists; pass --overwrite to replace it, or choose --out";
        return plan;
    }
    for (const auto& [what, p] : req.inputs)
        if (!p.empty() && within(dir, p)) {
            plan.problem = "output folder " + dir.string() + " holds " + what + " " + p.string() +
                           ", an input of this run; lbdem never replaces a folder holding its inputs, even "
                           "with --overwrite: choose another --out";
            return plan;
        }
    if (const std::string why = recordProblem(dir); !why.empty()) {
        plan.problem = why;
        return plan;
    }
    std::set<std::string> listed;
    for (const auto& n : readManifest(dir)) {
        if (!plainName(n)) {
            plan.problem = "output folder " + dir.string() + ": its file list " +
                           (dir / kManifestName).string() + " names '" + n +
                           "', not a file of this folder; refusing to replace the folder";
            return plan;
        }
        listed.insert(n);
    }
    listed.insert(kManifestName);
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        const auto s = fs::symlink_status(e.path(), ec);
        if (listed.count(name) && fs::is_regular_file(s)) {
            plan.remove.push_back(e.path());
            continue;
        }
        if (isOutputName(name)) {
            plan.problem = "output folder " + dir.string() + " holds " + name +
                           ", which this run would write but which lbdem did not write there (it is not in " +
                           kManifestName + "); refusing to replace it: move it away or choose another --out";
            plan.remove.clear();
            return plan;
        }
        plan.kept.push_back(name);
    }
    std::sort(plan.remove.begin(), plan.remove.end());
    std::sort(plan.kept.begin(), plan.kept.end());
    return plan;
}

FolderPlan prepareOutputFolder(const FolderRequest& req) {
    FolderPlan plan = planOutputFolder(req);
    if (!plan.problem.empty()) throw std::invalid_argument(plan.problem);
    std::error_code ec;
    for (const auto& f : plan.remove) { // the file list last: an interrupted removal can be repeated
        if (f.filename() == kManifestName) continue;
        fs::remove(f, ec);
        if (ec) throw OutputError("cannot remove " + f.string() + " of the earlier run: " + ec.message());
    }
    fs::remove(req.dir / kManifestName, ec);
    if (ec) throw OutputError("cannot remove " + (req.dir / kManifestName).string() + ": " + ec.message());
    fs::create_directories(req.dir, ec);
    if (ec) throw OutputError("cannot create output folder " + req.dir.string() + ": " + ec.message());
    cache().erase(key(req.dir));
    recordOutput(req.dir, {kManifestName});
    return plan;
}

void recordOutput(const fs::path& dir, const std::vector<std::string>& names) {
    const std::string k = key(dir);
    auto it = cache().find(k);
    if (it == cache().end()) {
        const auto existing = readManifest(dir);
        it = cache().emplace(k, std::set<std::string>(existing.begin(), existing.end())).first;
    }
    std::string lines;
    const bool fresh = !fs::exists(dir / kManifestName);
    if (fresh) lines += std::string(kManifestHeader) + "\n" + kManifestName + "\n";
    it->second.insert(kManifestName);
    for (const auto& n : names)
        if (it->second.insert(n).second) lines += n + "\n";
    if (lines.empty()) return;
    std::ofstream out(dir / kManifestName, std::ios::app);
    out << lines;
    out.flush();
    if (!out) throw OutputError("cannot write " + (dir / kManifestName).string() + " (disk full?)");
}

} // namespace lbdem::io
