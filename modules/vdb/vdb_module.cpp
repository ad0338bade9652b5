// libibatm_vdb.so's entry: the table of modules/vdb/vdb_module_abi.h.
#include "modules/vdb/vdb_module_abi.h"

#include "core/openvdb_field.h"

extern "C" __attribute__((visibility("default"))) const ibatm::IbatmVdbModule* ibatm_vdb_module()
{
    static const ibatm::IbatmVdbModule kModule = {ibatm::kIbatmVdbModuleAbi, ibatm::readOpenVdb};
    return &kModule;
}
