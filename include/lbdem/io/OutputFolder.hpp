// The output folder of a run and the record of what lbdem wrote in it.
//
// DIR/lbdem_files.txt lists, one name a line, every file lbdem created in DIR; a name is added
// before its file is created, so a run that is killed leaves no file of its own unlisted.
// DIR/run.json names that list ("manifest") and says "program": "lbdem". --overwrite replaces a
// folder only when its run.json is such a record, removes only the files the list names, and keeps
// everything else; it refuses a folder that holds an input of the run (the scene, a grain file or
// bed, the restart source), the current folder, a symbolic link, or a file that the new run would
// write but that the list does not name. Nothing here is collective: rank 0 plans and acts.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace lbdem::io {

inline constexpr const char* kManifestName = "lbdem_files.txt";

struct FolderRequest {
    std::filesystem::path dir;
    bool overwrite = false;
    /// The run's input files, as ("the scene file", path): a folder holding one is never replaced.
    std::vector<std::pair<std::string, std::filesystem::path>> inputs;
};

struct FolderPlan {
    std::string problem;                       // empty: the request can be carried out
    bool exists = false;                       // DIR exists (and is a folder)
    std::vector<std::filesystem::path> remove; // files of an earlier lbdem run in DIR
    std::vector<std::string> kept;             // entries of DIR that lbdem did not write (kept)
};

/// Looks at DIR and says what preparing it would do, or why it must not: changes nothing.
FolderPlan planOutputFolder(const FolderRequest& request);
/// Carries the plan out: removes the earlier run's files, creates DIR and starts its file list.
/// Throws std::invalid_argument with the plan's problem, OutputError when the disk fails.
FolderPlan prepareOutputFolder(const FolderRequest& request);

/// Adds `names` (plain file names in DIR) to DIR's file list before they are created (rank 0).
/// Each name is appended once per process. Throws OutputError when the list cannot be written.
void recordOutput(const std::filesystem::path& dir, const std::vector<std::string>& names);
/// Is `name` in DIR's file list (written by lbdem)?
bool isRecorded(const std::filesystem::path& dir, const std::string& name);
/// Does `name` look like a file an lbdem run writes (snapshot_*.h5, checkpoint_*.h5, series.csv, ...)?
bool isOutputName(const std::string& name);
/// The names in DIR's file list (empty if there is none).
std::vector<std::string> readManifest(const std::filesystem::path& dir);

} // namespace lbdem::io
