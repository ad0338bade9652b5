/// @file stats_file.h
/// @brief The `--stats FILE.json` of a render (SPEC §8).
#pragma once

#include "core/renderer.h"

#include <string>

namespace ibatm {

/// The stats as one JSON object (render_ms, load_ms, gradient_ms, skip_grid_ms, bind_ms, threads, width,
/// height, rays, samples_nominal, samples_evaluated, gradient_layout, volume_bytes).
std::string statsJson(const RenderStats& stats, double loadMs);

/// @throw IoError when the file's folder does not exist or is not writable.
void checkStatsWritable(const std::string& path);

/// Writes text to a temporary file in the target's folder and renames it into place.
void writeTextAtomic(const std::string& path, const std::string& text);

}  // namespace ibatm
