/// @file transparent_cells.h
/// @brief Which fine macro cells the render's transfer function makes fully transparent.
///
/// The kernel marches 16 rays in lock-step, so a sample costs it about a sixteenth of
/// one scalar step of the skipping walk. Walking cells for every ray at every segment
/// therefore cost more than it saved (results/bench/README.md). This per-render map
/// answers, with one lookup, whether a ray's next sample lies in a cell that could be
/// crossed at all (transparency is necessary for skipping in dvr and ibatm); only those
/// rays walk. It is a filter: a wrong "no" skips less, never changes the image. It also
/// clips each ray to the box of the cells that are not transparent (dvr) or not all 0
/// (mip, minip), so the empty space around sparse data (a padded VDB grid) is crossed
/// in O(1) instead of cell by cell.
#pragma once

#include "core/camera.h"
#include "core/macro_grid.h"
#include "core/transfer_function.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

namespace ibatm {

/// Whether every sample with s ∈ [sMin, sMax] and g ≤ gMax gets opacity 0 (SPEC §3).
inline bool transparentRange(const TransferFunction& tf, float sMin, float sMax, float gMax)
{
    const TransferFunction::Window w = tf.thresholdWindow();
    if (sMax < float(w.sLo) || sMin > float(w.sHi) || gMax < float(w.gLo)) return true;
    return tf.maxOpacity(sMin, sMax) == 0.0;
}

class TransparentCells {
public:
    /// @param level  the macro-grid level the lookup answers for: a ray walks only from
    ///               cells of that size that are transparent (see kernelFilterLevel).
    TransparentCells(const MacroGrid& grid, const TransferFunction& tf, int level)
        : mLevel(level), mCells(grid.cells(level)), mFine(grid.cells(0))
    {
        auto transparent = [&](const MacroGrid::Range& raw) {
            const MacroGrid::Range r = MacroGrid::widened(raw);
            return transparentRange(tf, r.sMin, r.sMax, r.gMax);
        };
        mTransparent.resize(size_t(mCells[0] * mCells[1] * mCells[2]));
        for (int64_t z = 0; z < mCells[2]; ++z)
            for (int64_t y = 0; y < mCells[1]; ++y)
                for (int64_t x = 0; x < mCells[0]; ++x)
                    mTransparent[size_t(x + mCells[0] * (y + mCells[1] * z))] = transparent(grid.range(level, x, y, z));
        for (int64_t z = 0; z < mFine[2]; ++z)
            for (int64_t y = 0; y < mFine[1]; ++y)
                for (int64_t x = 0; x < mFine[0]; ++x) {
                    const MacroGrid::Range& raw = grid.range(0, x, y, z);
                    const int64_t c[3] = {x, y, z};
                    const bool opaque = !transparent(raw), zero = raw.sMin == 0.0f && raw.sMax == 0.0f;
                    if (opaque) mOpaque.include(c);
                    if (!zero) mNonZero.include(c);
                    if (opaque || !zero || raw.gMax != 0.0f) mNotEmpty.include(c);
                }
    }

    /// Which cells a ray is clipped to: those not transparent (dvr); those whose
    /// samples are not all exactly 0 (mip and minip, which then fold in one 0); or those
    /// not empty, i.e. not transparent with s = 0 and ∇s = 0 at every sample (the
    /// leading samples ibatm's measures may cross at once).
    enum class Keep { Opaque, NonZero, NotEmpty };

    /// The samples [first, end) of a ray that may lie in a cell that is not transparent:
    /// outside the box of those cells every sample is transparent. A sample of margin at
    /// both ends covers rounding; first = end when the ray misses the box.
    void clip(const RaySamples& ray, Keep keep, int64_t& first, int64_t& end) const
    {
        const Box& box = keep == Keep::Opaque ? mOpaque : keep == Keep::NonZero ? mNonZero : mNotEmpty;
        first = 0, end = ray.count;
        double uIn = -std::numeric_limits<double>::infinity(), uOut = std::numeric_limits<double>::infinity();
        for (int a = 0; a < 3; ++a) {
            if (box.lo[a] > box.hi[a]) {  // no such cell at all
                first = end;
                return;
            }
            // Cell c holds positions [8c, 8c + 8); the outermost cells also hold what clamps into them.
            const double lo = box.lo[a] == 0 ? -1e300 : double(box.lo[a] * MacroGrid::kCell);
            const double hi = box.hi[a] == mFine[a] - 1 ? 1e300 : double((box.hi[a] + 1) * MacroGrid::kCell);
            const double p = ray.p0[a], d = ray.stepIndex[a];
            if (d == 0.0) {
                if (p < lo || p > hi) {
                    first = end;
                    return;
                }
                continue;
            }
            const double t0 = (lo - p) / d, t1 = (hi - p) / d;
            uIn = std::max(uIn, std::min(t0, t1));
            uOut = std::min(uOut, std::max(t0, t1));
        }
        if (uIn > uOut) {
            first = end;
            return;
        }
        if (uIn - ray.offset > double(ray.count)) {
            first = end;
            return;
        }
        if (uIn > -1e18) first = std::clamp<int64_t>(int64_t(std::floor(uIn - ray.offset)) - 1, 0, ray.count);
        if (uOut < 1e18) end = std::clamp<int64_t>(int64_t(std::ceil(uOut - ray.offset)) + 2, first, ray.count);
    }

    /// Whether the cell (of the map's level) holding the box-local index position p is
    /// transparent.
    bool at(const std::array<float, 3>& p) const
    {
        const float perCell = 1.0f / float(MacroGrid::cellSize(mLevel));
        int64_t c[3];
        for (int a = 0; a < 3; ++a) c[a] = std::clamp<int64_t>(int64_t(p[a] * perCell), 0, mCells[a] - 1);
        return mTransparent[size_t(c[0] + mCells[0] * (c[1] + mCells[1] * c[2]))] != 0;
    }

private:
    int mLevel;
    std::array<int64_t, 3> mCells, mFine;  // cells at mLevel, fine cells
    std::vector<uint8_t> mTransparent;
    struct Box {
        std::array<int64_t, 3> lo{INT64_MAX, INT64_MAX, INT64_MAX}, hi{-1, -1, -1};
        void include(const int64_t c[3])
        {
            for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
        }
    };
    Box mOpaque, mNonZero, mNotEmpty;  // cell boxes
};

}  // namespace ibatm
