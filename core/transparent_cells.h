/// @file transparent_cells.h
/// @brief Which fine macro cells the render's transfer function makes fully transparent.
///
/// The kernel marches 16 rays in lock-step, so a sample costs it about a sixteenth of
/// one scalar step of the skipping walk. Walking cells for every ray at every segment
/// therefore cost more than it saved (results/bench/README.md). This per-render map
/// answers, with one lookup, whether a ray's next sample lies in a cell that could be
/// crossed at all (transparency is necessary for skipping in dvr and ibatm); only those
/// rays walk. It is a filter: a wrong "no" skips less, never changes the image.
#pragma once

#include "core/macro_grid.h"
#include "core/transfer_function.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace ibatm {

/// Whether every sample with s ∈ [sMin, sMax] and g ≤ gMax gets opacity 0 (SPEC §3).
inline bool transparentRange(const TransferFunction& tf, float sMin, float sMax, float gMax)
{
    if (sMax < float(tf.intensityLo) || sMin > float(tf.intensityHi)) return true;
    if (tf.cutsGradient() && gMax < float(tf.gradientLo)) return true;
    return tf.maxOpacity(sMin, sMax) == 0.0;
}

class TransparentCells {
public:
    TransparentCells(const MacroGrid& grid, const TransferFunction& tf) : mCells(grid.cells(0))
    {
        mTransparent.resize(size_t(mCells[0] * mCells[1] * mCells[2]));
        for (int64_t z = 0; z < mCells[2]; ++z)
            for (int64_t y = 0; y < mCells[1]; ++y)
                for (int64_t x = 0; x < mCells[0]; ++x) {
                    const MacroGrid::Range r = MacroGrid::widened(grid.range(0, x, y, z));
                    mTransparent[size_t(x + mCells[0] * (y + mCells[1] * z))] =
                        transparentRange(tf, r.sMin, r.sMax, r.gMax);
                }
    }

    /// Whether the fine cell holding the box-local index position p is transparent.
    bool at(const std::array<float, 3>& p) const
    {
        int64_t c[3];
        for (int a = 0; a < 3; ++a)
            c[a] = std::clamp<int64_t>(int64_t(p[a] * (1.0f / MacroGrid::kCell)), 0, mCells[a] - 1);
        return mTransparent[size_t(c[0] + mCells[0] * (c[1] + mCells[1] * c[2]))] != 0;
    }

private:
    std::array<int64_t, 3> mCells;
    std::vector<uint8_t> mTransparent;
};

}  // namespace ibatm
