/// @file render_cost.h
/// @brief The planned cost of one render, before its volume is loaded: what a shard's
///        share is balanced by.
#pragma once

#include "core/render_settings.h"

#include <yaml-cpp/yaml.h>

#include <cstdint>

namespace ibatm {

/// Nominal samples: pixels × samples per ray (the volume's diagonal in voxels over the
/// step). The grid size comes from the volume section (`size` or `dims`, generators and
/// raw files); a file whose size is only in its header counts as 256³, which is exact
/// enough to balance renders of one volume against each other.
int64_t plannedRenderCost(const RenderSettings& settings, const YAML::Node& volume);

}  // namespace ibatm
