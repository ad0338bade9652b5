/// @file vdb_reader.h
/// @brief Opens a .vdb file and picks the scalar grid to render (SPEC §8 `grid`).
#pragma once

#include "core/vdb_field.h"

#include <array>
#include <memory>
#include <optional>
#include <string>

namespace ibatm {

/// Reads grid `gridName` of `path`, or the first FloatGrid/DoubleGrid when it is empty.
/// The first call loads OpenVDB (libibatm_vdb.so, core/module_loader.h), unless the
/// program has the VDB code linked in (the test programs do).
/// @throw IoError naming `path` when it is not an OpenVDB file, the named grid is absent
///        or not scalar, or there is no scalar grid; the message lists every grid and type.
///        Error if the module is missing.
std::shared_ptr<VdbField> readVdb(const std::string& path, const std::string& gridName,
                                  std::optional<std::array<double, 2>> window);

}  // namespace ibatm
