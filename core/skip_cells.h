/// @file skip_cells.h
/// @brief The macro cells as one render's skipping sees them (MODEL.md §8).
///
/// For every cell of every level: its range widened to bound float samples, and whether
/// the render's transfer function makes the whole cell transparent. Both are computed
/// once per render, so a ray's walk costs a table lookup per cell tried, not a transfer-
/// function evaluation (on the chest CT, ibatm with two measures tries about 750 000
/// cells per render).
///
/// The kernel marches 16 rays in lock-step, so a sample costs it about a sixteenth of
/// one scalar step of the skipping walk. Walking cells for every ray at every segment
/// therefore cost more than it saved (results/bench/README.md). One lookup answers
/// whether a ray's next sample lies in a cell, of the filter level, that could be
/// crossed at all (transparency is necessary for skipping in dvr and ibatm); only those
/// rays walk. It is a filter: a wrong "no" skips less, never changes the image. The
/// table also clips each ray to the box of the cells that are not transparent (dvr) or
/// not all 0 (mip, minip), so the empty space around sparse data (a padded VDB grid) is
/// crossed in O(1) instead of cell by cell.
#pragma once

#include "core/camera.h"
#include "core/macro_grid.h"
#include "core/render_settings.h"
#include "core/transfer_function.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace ibatm {

/// Whether a mode can cross any span in closed form: not mida and attenuated_mip, where
/// every sample counts. Only these renders build SkipCells, and only their rays walk.
inline bool crossesSpans(Mode mode) { return mode != Mode::Mida && mode != Mode::AttenuatedMip; }

/// Whether every sample with s ∈ [sMin, sMax] and g ≤ gMax gets opacity 0 (SPEC §3).
inline bool transparentRange(const TransferFunction& tf, float sMin, float sMax, float gMax)
{
    const TransferFunction::Window w = tf.thresholdWindow();
    if (sMax < float(w.sLo) || sMin > float(w.sHi) || gMax < float(w.gLo)) return true;
    return tf.maxOpacity(sMin, sMax) == 0.0;
}

class SkipCells {
public:
    /// A cell as a walk tries it.
    struct Cell {
        MacroGrid::Range range;    ///< MacroGrid::widened: bounds every float sample in the cell
        bool transparent = false;  ///< every such sample has opacity 0
    };

    /// @param filterLevel  the level at() answers for: a ray walks only from cells of
    ///                     that size that are transparent (see walkLevel in renderer.cpp).
    SkipCells(const MacroGrid& grid, const TransferFunction& tf, int filterLevel)
        : mFilterLevel(filterLevel)
    {
        for (int level = 0; level < MacroGrid::kLevels; ++level) {
            const auto& n = mCounts[size_t(level)] = grid.cells(level);
            auto& cells = mCells[size_t(level)];
            cells.resize(size_t(n[0] * n[1] * n[2]));
            tbb::parallel_for(int64_t(0), n[2], [&](int64_t z) {
                for (int64_t y = 0; y < n[1]; ++y)
                    for (int64_t x = 0; x < n[0]; ++x) {
                        Cell& c = cells[size_t(x + n[0] * (y + n[1] * z))];
                        c.range = MacroGrid::widened(grid.range(level, x, y, z));
                        c.transparent = transparentRange(tf, c.range.sMin, c.range.sMax, c.range.gMax);
                    }
            });
        }
        const auto& fine = mCounts[0];
        for (int64_t z = 0; z < fine[2]; ++z)
            for (int64_t y = 0; y < fine[1]; ++y)
                for (int64_t x = 0; x < fine[0]; ++x) {
                    const Cell& cell = this->cell(0, x, y, z);
                    const int64_t c[3] = {x, y, z};
                    const bool zero = cell.range.sMin == 0.0f && cell.range.sMax == 0.0f;  // kept exact
                    if (!cell.transparent) mOpaque.include(c);
                    if (!zero) mNonZero.include(c);
                    if (!cell.transparent || !zero || cell.range.gMax != 0.0f) mNotEmpty.include(c);
                }
    }

    /// For a batch of renders with several transfer functions (core/batch_kernel.h): a
    /// cell stays transparent only where it is under `tf` too, and the boxes follow.
    void alsoTransparentUnder(const TransferFunction& tf)
    {
        for (auto& cells : mCells)
            for (Cell& c : cells)
                c.transparent = c.transparent && transparentRange(tf, c.range.sMin, c.range.sMax, c.range.gMax);
        mOpaque = mNotEmpty = Box{};
        const auto& fine = mCounts[0];
        for (int64_t z = 0; z < fine[2]; ++z)
            for (int64_t y = 0; y < fine[1]; ++y)
                for (int64_t x = 0; x < fine[0]; ++x) {
                    const Cell& cell = this->cell(0, x, y, z);
                    const int64_t c[3] = {x, y, z};
                    const bool zero = cell.range.sMin == 0.0f && cell.range.sMax == 0.0f;
                    if (!cell.transparent) mOpaque.include(c);
                    if (!cell.transparent || !zero || cell.range.gMax != 0.0f) mNotEmpty.include(c);
                }
    }

    /// Cells per axis at a level (MacroGrid::cells).
    const std::array<int64_t, 3>& counts(int level) const { return mCounts[size_t(level)]; }
    const Cell& cell(int level, int64_t x, int64_t y, int64_t z) const
    {
        const auto& n = mCounts[size_t(level)];
        return mCells[size_t(level)][size_t(x + n[0] * (y + n[1] * z))];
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
        const auto& fine = mCounts[0];
        first = 0, end = ray.count;
        double uIn = -std::numeric_limits<double>::infinity(), uOut = std::numeric_limits<double>::infinity();
        for (int a = 0; a < 3; ++a) {
            if (box.lo[a] > box.hi[a]) {  // no such cell at all
                first = end;
                return;
            }
            // Cell c holds positions [8c, 8c + 8); the outermost cells also hold what clamps into them.
            const double lo = box.lo[a] == 0 ? -1e300 : double(box.lo[a] * MacroGrid::kCell);
            const double hi = box.hi[a] == fine[a] - 1 ? 1e300 : double((box.hi[a] + 1) * MacroGrid::kCell);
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

    /// Whether the filter level's cell holding the box-local index position p is
    /// transparent.
    bool at(const float p[3]) const
    {
        const float perCell = 1.0f / float(MacroGrid::cellSize(mFilterLevel));
        const auto& n = mCounts[size_t(mFilterLevel)];
        int64_t c[3];
        for (int a = 0; a < 3; ++a) c[a] = std::clamp<int64_t>(int64_t(p[a] * perCell), 0, n[a] - 1);
        return cell(mFilterLevel, c[0], c[1], c[2]).transparent;
    }

private:
    int mFilterLevel;
    std::array<std::array<int64_t, 3>, MacroGrid::kLevels> mCounts{};
    std::array<std::vector<Cell>, MacroGrid::kLevels> mCells;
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
