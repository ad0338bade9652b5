/// @file vdb_module_abi.h
/// @brief The entry of libibatm_vdb.so, the module that holds OpenVDB.
///
/// OpenVDB and its libraries cost about 90 ms of CPU to load (64 000 symbol relocations),
/// so the ibatm executable does not link it; the first .vdb volume loads this module
/// (core/vdb_reader.h). Unlike modules/oiio, this module is ibatm's own code
/// (core/openvdb_field.cpp, vdb_reader.cpp, MacroGrid's VDB constructor) built against
/// OpenVDB: it binds to the rest of ibatm in the executable that loads it (which
/// exports its symbols, ENABLE_EXPORTS), so C++ types cross the boundary and a module
/// serves the build it came from (kIbatmVdbModuleAbi refuses one of another interface).
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>

namespace ibatm {

class VdbField;

/// Bumped whenever VdbField or this table changes.
constexpr int kIbatmVdbModuleAbi = 1;

struct IbatmVdbModule {
    int abi;  ///< kIbatmVdbModuleAbi
    std::shared_ptr<VdbField> (*read)(const std::string& path, const std::string& gridName,
                                      std::optional<std::array<double, 2>> window);
};

}  // namespace ibatm

/// The module's entry; also linked straight into programs that carry the VDB code.
extern "C" const ibatm::IbatmVdbModule* ibatm_vdb_module();
