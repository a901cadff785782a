// The version of lbdem (CMake's project VERSION) and the git commit it was built from ("-dirty"
// when the tree had uncommitted changes; "unknown" outside a git checkout). Written into run.json
// and as the root attribute lbdem_version of every HDF5 file lbdem writes.
#pragma once

#include <string>

namespace lbdem {

extern const char* const kVersion;
extern const char* const kGitCommit;

/// "lbdem 0.1.0 (commit 1234abcd5678)"
inline std::string versionText() {
    return std::string("lbdem ") + kVersion + " (commit " + kGitCommit + ")";
}

} // namespace lbdem
