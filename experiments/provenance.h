/// @file provenance.h
/// @brief What `provenance.json` records about a run: code, build, libraries, machine.
///
/// Enough to tell whether two result folders can be compared: the git commit and whether
/// the working tree had uncommitted changes, the compiler and the flags the build used
/// (baked in by experiments/CMakeLists.txt), the library versions, and the machine.
#pragma once

#include "core/checksum.h"
#include "experiments/json_writer.h"

#include <string>

namespace ibatm {

struct GitState {
    std::string commit;  ///< "" when `git` or the repository is unavailable
    bool dirty = false;  ///< tracked files differ from the commit
};

/// Asks `git -C repo` for HEAD and `status --porcelain --untracked-files=no`.
GitState gitState(const std::string& repo);

/// Writes "build", "libraries" and "machine" keys into an open JSON object.
void writeBuildAndMachine(JsonWriter& json);

/// The current UTC time as ISO 8601 ("2024-05-01T12:00:00Z").
std::string utcNow();

/// The running executable's bytes (FNV-1a of /proc/self/exe), "" where unreadable: the
/// identity of the renderer, so that results cached by config hash are redone after
/// any rebuild that changes the code, and kept after one that does not.
const std::string& executableChecksum();

/// The folder of the ibatm sources this binary was built from (for the plot script).
std::string sourceDir();

}  // namespace ibatm
