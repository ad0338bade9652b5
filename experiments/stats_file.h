/// @file stats_file.h
/// @brief The `--stats FILE.json` of a render (SPEC §8).
#pragma once

#include "core/renderer.h"

#include <string>
#include <variant>
#include <vector>

namespace ibatm {

/// One key of the stats and its value.
struct StatsField {
    const char* key;
    std::variant<double, int64_t, std::string> value;
};

/// The stats' keys in order (render_ms, load_ms, gradient_ms, skip_grid_ms, bind_ms, threads, width,
/// height, rays, samples_nominal, samples_evaluated, gradient_layout, volume_bytes): the
/// file's, and the Python module's stats dict.
std::vector<StatsField> statsFields(const RenderStats& stats, double loadMs);

/// The stats as one JSON object of statsFields().
std::string statsJson(const RenderStats& stats, double loadMs);

/// @throw IoError when the file's folder does not exist or is not writable.
void checkStatsWritable(const std::string& path);

/// Writes text to a temporary file in the target's folder and renames it into place.
void writeTextAtomic(const std::string& path, const std::string& text);

}  // namespace ibatm
