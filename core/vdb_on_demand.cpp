// readVdb(): OpenVDB's side of ibatm from libibatm_vdb.so, loaded on the first .vdb
// (modules/vdb/vdb_module_abi.h), or linked in where a program carries it.
#include "core/vdb_reader.h"

#include "core/errors.h"
#include "core/module_loader.h"
#include "modules/vdb/vdb_module_abi.h"

// Weak: null in the ibatm executable, defined where the VDB code is linked in.
extern "C" const ibatm::IbatmVdbModule* ibatm_vdb_module() __attribute__((weak));

namespace ibatm {

namespace {

const IbatmVdbModule& vdbModule()
{
    using Entry = const IbatmVdbModule* (*)();
    const Entry entry = ibatm_vdb_module ? ibatm_vdb_module
                                         : reinterpret_cast<Entry>(moduleSymbol("libibatm_vdb.so", "ibatm_vdb_module",
                                                                                "reading .vdb volumes"));
    const IbatmVdbModule* module = entry();
    if (!module || module->abi != kIbatmVdbModuleAbi)
        throw Error("the module libibatm_vdb.so belongs to another ibatm build (ABI " +
                    std::to_string(module ? module->abi : 0) + ", expected " + std::to_string(kIbatmVdbModuleAbi) +
                    "); reinstall ibatm or rebuild it");
    return *module;
}

}  // namespace

std::shared_ptr<VdbField> readVdb(const std::string& path, const std::string& gridName,
                                  std::optional<std::array<double, 2>> window)
{
    return vdbModule().read(path, gridName, window);
}

}  // namespace ibatm
