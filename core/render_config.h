/// @file render_config.h
/// @brief A render config (SPEC §8): YAML file + --set overrides → settings + volume.
///
/// Every value is read through ParamDict, so a wrong type, an out-of-range value or
/// an unknown key is a ConfigError naming file, line and key, raised before any
/// pixel is rendered or any output file is touched.
#pragma once

#include "core/measure_registry.h"
#include "core/param_dict.h"
#include "core/render_settings.h"
#include "core/volume.h"

#include <yaml-cpp/yaml.h>

#include <memory>
#include <string>
#include <vector>

namespace ibatm {

struct OutputSettings {
    std::string hdr = "out.exr";  ///< "" = do not write
    std::string ldr = "out.png";  ///< "" = do not write
};

/// A parsed render config with its volume loaded.
struct RenderJob {
    std::string configPath;
    RenderSettings settings;
    OutputSettings output;
    Volume volume;
    YAML::Node resolved;  ///< every key with its value, defaults filled in
    double loadMs = 0;
};

/// Reads a YAML file. @throw IoError (unreadable) or ConfigError (syntax, with line).
YAML::Node loadYamlFile(const std::string& path);

/// Applies `dotted.key=value` (value parsed as YAML) to `root`, creating maps along
/// the way, and records the key in `origin`. @throw UsageError when malformed.
void applyOverride(YAML::Node& root, const std::string& assignment, ConfigOrigin& origin);

/// Reads every section but `volume` (and `output`) from the config root.
RenderSettings parseRenderSettings(ParamDict& root, const MeasureRegistry& registry);

/// Reads `output`.
OutputSettings parseOutputSettings(ParamDict& root);

/// Parses the config file with overrides, loads the volume, rejects unknown keys.
RenderJob loadRenderJob(const std::string& path, const std::vector<std::string>& overrides,
                        const MeasureRegistry& registry);

/// The same from an in-memory YAML root (tests, experiments); `baseDir` anchors paths,
/// `checksum` is loadVolume()'s.
RenderJob loadRenderJob(YAML::Node root, std::shared_ptr<const ConfigOrigin> origin, const std::string& baseDir,
                        const MeasureRegistry& registry, SourceChecksum checksum = SourceChecksum::Compute);

}  // namespace ibatm
