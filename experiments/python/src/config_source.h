/// @file config_source.h
/// @brief A render config given from Python: a file, YAML text or a dict, plus overrides.
///
/// The config is read as `ibatm render` reads it: the same YAML, the same overrides
/// (`--set KEY=VALUE`, so errors in them name "--set"), `data:` volume paths resolved
/// against the same data root, every key checked.
#pragma once

#include "core/render_config.h"

#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace ibatm::python {

/// How the Python layer (ibatm/__init__.py) classified the config argument.
enum class ConfigKind { Path, Text, Map };

struct ConfigSource {
    YAML::Node root;
    std::shared_ptr<ConfigOrigin> origin;
    std::string baseDir = ".";   ///< relative volume paths start here
    std::string dataRoot;        ///< the data_root argument ("" = IBATM_DATA or the default)
};

/// Reads the config: `source` is a path (str), YAML text (str) or a dict, by `kind`.
/// `overrides` are (dotted key, value) pairs applied in order.
/// @throw ConfigError / IoError as `ibatm render`, UsageError for a malformed key.
ConfigSource readConfig(ConfigKind kind, pybind11::handle source,
                        const std::vector<std::pair<std::string, pybind11::object>>& overrides,
                        const std::string& dataRoot);

/// Sets one dotted key as an override (`--set KEY=VALUE`).
void setOverride(ConfigSource& config, const std::string& key, pybind11::handle value);

/// Every section but the volume's, checked; the `volume` section is ignored (the
/// caller renders a Volume of its own). The config's `plugins:` are loaded first
/// (relative to its file's folder; to the current folder for a dict or text).
/// `resolved` receives the resolved config.
RenderSettings parseSettings(const ConfigSource& config, YAML::Node* resolved = nullptr);

/// Only the `volume` section, loaded (a `data:` path is resolved in `config` first).
/// @throw ConfigError when it is absent.
Volume loadConfigVolume(ConfigSource& config);

/// The registry every render of the module uses: the built-in measures, the plugins of
/// IBATM_PLUGIN_PATH (loaded on first use), those of configs' `plugins:` lists and of
/// loadPlugin, and the measures registered from Python (python_measure.h). Changed only
/// with the GIL held.
MeasureRegistry& moduleRegistry();

/// Loads a measure plugin into moduleRegistry() (core/measure_plugin.h); returns the
/// names it added (none when loaded before). @throw IoError naming the file.
std::vector<std::string> loadPlugin(const std::string& path);

}  // namespace ibatm::python
