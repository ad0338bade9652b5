/// @file yaml_keys.h
/// @brief Keys given twice in one YAML map, which yaml-cpp accepts silently.
///
/// yaml-cpp keeps both entries of a repeated key and a lookup returns one of them, so
/// `camera: {width: 64, width: 512}` would render with one width and never say so.
/// Every config and experiment file is checked after parsing instead.
#pragma once

#include "core/errors.h"

#include <yaml-cpp/yaml.h>

#include <string>

namespace ibatm {

/// @throw ConfigError at the second occurrence (file:line:column, the dotted key),
///        naming the line of the first, when a map of `root` has a key twice.
void checkDuplicateKeys(const YAML::Node& root, const std::string& file);

}  // namespace ibatm
