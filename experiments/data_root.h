/// @file data_root.h
/// @brief Where the real volumes live, and the `data:` prefix that refers to them.
///
/// Configs name shared data as `volume.path: data:engine_256x256x128_uint8.nhdr`, a
/// path relative to the data root, so the same config works on every machine. The
/// root is, in this order: `--data-root DIR`, the environment variable `IBATM_DATA`, or
/// `../shared/data` next to the repository that holds the experiment file (found by
/// walking up to the folder with `.git`). A file missing from the root is not an error
/// for `ibatm run`: the variant renders the experiment's built-in fallback volume and
/// says so in stdout, the montage and index.html.
#pragma once

#include "core/param_dict.h"

#include <yaml-cpp/yaml.h>

#include <string>

namespace ibatm {

/// The prefix of a data-root-relative volume path.
inline constexpr const char* kDataPrefix = "data:";

struct DataRoot {
    std::string dir;     ///< absolute folder ("" when no candidate was found)
    std::string source;  ///< "--data-root", "IBATM_DATA" or "default (../shared/data)"
    bool exists = false; ///< the folder exists
};

/// Picks the data root (see the file comment). `cliValue` is --data-root ("" = not given);
/// `experimentFile` anchors the default.
DataRoot findDataRoot(const std::string& cliValue, const std::string& experimentFile);

/// The folder holding `.git` at or above `start` ("" when there is none).
std::string findRepositoryRoot(const std::string& start);

/// True when `path` starts with `data:`.
bool isDataPath(const std::string& path);

/// The file `data:REL` names under `root` (no check that it exists).
std::string resolveDataPath(const DataRoot& root, const std::string& path);

/// Replaces a config's `volume.path: data:REL` with the file under the data root
/// (findDataRoot(cliValue, configFile)); other paths are left as they are. A single
/// render has no fallback volume, so a missing file is a config error naming the key's
/// line in `origin.file` (or "--set" when overridden), ending with `rootOption`, how the
/// caller gives a data root ("--data-root DIR", "data_root=DIR").
/// @throw ConfigError when the file is not there.
void resolveDataVolumePath(YAML::Node& root, const ConfigOrigin& origin, const std::string& cliValue,
                           const std::string& configFile, const std::string& rootOption);

}  // namespace ibatm
