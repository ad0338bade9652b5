/// @file vdb_reader.cpp
/// @brief readOpenVdb: the file reading behind readVdb(), in libibatm_vdb.so.
#include "core/openvdb_field.h"

#include "core/errors.h"

#include <openvdb/io/File.h>

#include <filesystem>

namespace ibatm {

std::shared_ptr<VdbField> readOpenVdb(const std::string& path, const std::string& gridName,
                                      std::optional<std::array<double, 2>> window)
{
    // Idempotent; registers the grid types the file reader needs.
    openvdb::initialize();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw IoError(path, "no such file");

    openvdb::GridBase::Ptr grid;
    try {
        openvdb::io::File file(path);
        try {
            file.open(false);  // no delayed loading: the file may change after we return
        } catch (const openvdb::Exception& e) {
            throw IoError(path, std::string("not a readable OpenVDB file (") + e.what() + ")");
        }
        const openvdb::GridPtrVecPtr metas = file.readAllGridMetadata();
        auto isScalar = [](const openvdb::GridBase& g) {
            return g.isType<openvdb::FloatGrid>() || g.isType<openvdb::DoubleGrid>();
        };
        std::string listing;
        for (const auto& g : *metas)
            listing += (listing.empty() ? "" : ", ") + g->getName() + " (" + g->valueType() + ")";
        if (listing.empty()) listing = "none";
        // A grid may be unnamed (""), so "found" is tracked apart from the name.
        bool found = false;
        std::string chosen;
        for (const auto& g : *metas) {
            if (gridName.empty() ? !isScalar(*g) : g->getName() != gridName) continue;
            if (!isScalar(*g))
                throw IoError(path, "grid \"" + gridName + "\" has value type " + g->valueType() +
                                        "; ibatm needs a scalar float or double grid. Grids: " + listing);
            chosen = g->getName();
            found = true;
            break;
        }
        if (!found) {
            if (!gridName.empty()) throw IoError(path, "no grid named \"" + gridName + "\". Grids: " + listing);
            throw IoError(path, "no scalar (float or double) grid. Grids: " + listing);
        }
        grid = file.readGrid(chosen);
        file.close();
    } catch (const openvdb::Exception& e) {
        throw IoError(path, std::string("cannot read: ") + e.what());
    }
    return std::make_shared<OpenVdbField>(grid, path, window);
}

}  // namespace ibatm
