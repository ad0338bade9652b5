/// @file openvdb_field.h
/// @brief VdbField (core/vdb_field.h) on OpenVDB's grids: compiled into libibatm_vdb.so
///        (modules/vdb), and into the test programs, never into the ibatm executable.
#pragma once

#include "core/vdb_field.h"

#include <openvdb/openvdb.h>

#include <array>
#include <memory>
#include <optional>
#include <string>

namespace ibatm {

class OpenVdbField final : public VdbField {
public:
    /// Takes a FloatGrid or DoubleGrid (anything else: IoError naming `path`).
    /// The grid's transform must be an axis-aligned scale and translation.
    OpenVdbField(openvdb::GridBase::Ptr grid, const std::string& path,
                 std::optional<std::array<double, 2>> window);

    const VolumeGeometry& geometry() const override { return mGeom; }
    const VolumeStats& stats() const override { return mStats; }
    const std::string& gridName() const override { return mGridName; }
    void setWorld(const std::array<double, 3>& spacing, const std::array<double, 3>& origin) override;
    void setSource(const std::string& source, const std::string& checksum) override;
    void computeGradients() override;
    bool hasGradients() const override { return bool(mGradient); }
    double gradientMax() const override { return mGradientMax; }
    std::shared_ptr<const MacroGrid> macroGrid() const override;
    std::unique_ptr<SamplerImpl> newSampler() const override;

    /// The grid's values as float, unnormalised (for building a MacroGrid).
    const openvdb::FloatGrid& floatGrid() const { return *mFloat; }
    /// ∇s/G per voxel; null until computeGradients().
    const openvdb::Vec3fGrid* gradientGrid() const { return mGradient.get(); }

private:
    struct Accessors;
    openvdb::GridBase::Ptr mGrid;           // FloatGrid or DoubleGrid, as loaded
    openvdb::FloatGrid::Ptr mFloat;         // the same values as float (shared when already float)
    openvdb::Vec3fGrid::Ptr mGradient;      // ∇s/G, null until computeGradients()
    VolumeGeometry mGeom;
    VolumeStats mStats;
    std::string mGridName;
    double mGradientMax = 0;
};

/// What readVdb() does once the module is loaded (core/vdb_reader.h documents it).
std::shared_ptr<VdbField> readOpenVdb(const std::string& path, const std::string& gridName,
                                      std::optional<std::array<double, 2>> window);

}  // namespace ibatm
