/// @file macro_grid.h
/// @brief Min–max macro cells for exact empty-space skipping (issue: speed).
///
/// The volume's box is cut into cells of kCell³ voxels. Each cell stores the range of
/// its voxel values, s ∈ [sMin, sMax] and |∇s/G| ≤ gMax, over the cell's voxels plus a
/// one-voxel apron, so a sample anywhere in the cell (even a float rounding away from
/// it) has all eight trilinear corners inside. A float interpolation can leave the
/// corners' range by an ulp, so skipping uses widened() bounds; only where every voxel
/// is exactly 0 (which interpolates to exactly 0) are they kept as they are.
#pragma once

#include "core/volume.h"

#include <array>
#include <cstdint>
#include <vector>

namespace ibatm {

class OpenVdbField;

class MacroGrid {
public:
    static constexpr int kCell = 8;    ///< voxels per fine cell side
    static constexpr int kLevels = 3;  ///< cells of 8, 16 and 32 voxels

    struct Range {
        float sMin = 0, sMax = 0;
        float gMax = 0;  ///< +inf when the field has no gradients yet
    };

    explicit MacroGrid(const DenseField& field);
    /// Compiled into libibatm_vdb.so only (modules/vdb): OpenVDB is loaded on demand.
    explicit MacroGrid(const OpenVdbField& field);

    /// Level 0: fine cells of kCell voxels; each level above: cells twice as wide, the
    /// union of the 2³ cells below, so a ray crosses wide empty space in a few steps.
    const std::array<int64_t, 3>& cells(int level) const { return mCells[size_t(level)]; }
    /// Voxels per cell side at a level.
    static constexpr int cellSize(int level) { return kCell << level; }
    const Range& range(int level, int64_t cx, int64_t cy, int64_t cz) const
    {
        const auto& c = mCells[size_t(level)];
        return mRanges[size_t(level)][size_t(cx + c[0] * (cy + c[1] * cz))];
    }
    /// Ranges over the whole volume.
    const Range& global() const { return mGlobal; }

    /// A range widened to bound every float sample taken inside its cell.
    static Range widened(Range r);

private:
    /// Takes the fine cells' ranges, builds the levels above and the global range.
    void finish(std::vector<Range>& raw);

    std::array<std::array<int64_t, 3>, kLevels> mCells{};
    std::array<std::vector<Range>, kLevels> mRanges;
    Range mGlobal;
};

}  // namespace ibatm
