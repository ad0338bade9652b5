/// @file voxel_passes.h
/// @brief The streaming passes over a dense volume's native voxels (SPEC §1–2).
///
/// Each is one parallel pass that reads the voxels once and writes only what the render
/// reads: the finite data range, the normalised values, G = max |∇s|, the packed
/// {s, ∇s/G} records. Results do not depend on the thread count.
#pragma once

#include "core/raw_grid.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace ibatm {

class ConsumedSlabs;

/// What a scan of the native values finds (SPEC §1).
struct ValueRange {
    double min = 0, max = 0;  ///< over finite voxels; both 0 when none is finite
    size_t nonFinite = 0;     ///< NaN and ±Inf voxels
};
ValueRange scanValueRange(const RawGrid& grid);

/// The range of s and the largest |∇s/G| over a box of voxels.
struct CellRange {
    float sMin = 0, sMax = 0, gMax = 0;
};

/// s = float(normaliseValue(v, lo, hi)) for every voxel, x fastest, into out[voxelCount()].
void normaliseValues(const RawGrid& grid, double lo, double hi, float* out);

/// G of SPEC §2: the largest |∇s| over all voxel centres, ∇s from numpy.gradient(s,
/// *spacing, edge_order=1) in double on s normalised in double.
/// Screens the rows in float and recomputes in double only those that may hold the
/// largest (core/gradient_max.cpp); the same bits as gradientMaxOfEveryVoxel().
double gradientMax(const RawGrid& grid, double lo, double hi);

/// gradientMax() by the float screen alone: nothing where its error bound does not hold
/// (float64 voxels, a window float cannot hold, extreme magnitudes, too many candidates).
std::optional<double> screenedGradientMax(const RawGrid& grid, double lo, double hi);

/// gradientMax() with the double gradient of every voxel: its reference, and what it
/// falls back to where the float screen gives no bound.
double gradientMaxOfEveryVoxel(const RawGrid& grid, double lo, double hi);

/// Records of a packed layout with these strides: up to the last voxel's, and one past it
/// (the sampler's 8-wide loads read voxel x + 1 even where the x axis has one voxel).
int64_t packedRecordCount(const std::array<int64_t, 3>& dims, const std::array<int64_t, 3>& strides);

/// Writes the packed records {s, ∇s/G} (4 floats; components 0 when G = 0) of voxel
/// (i, j, k) at record i + j·strides[1] + k·strides[2] of `out`, with the same bits as
/// float(double(float(∇s)) / G-scaled), and zeros in every other record of the
/// packedRecordCount() (between rows and slabs, and past the last voxel): `out` may be
/// uninitialised memory, which the pass then touches first on every core. With
/// `cells`, the same pass also gives what cellRanges(grid, lo, hi, gMax, cell) would.
/// With `consumed` (over the grid's slabs), the pass reports each output slab written, so
/// that its input goes back to the kernel as the pass runs.
void packValueGradients(const RawGrid& grid, double lo, double hi, double gMax,
                        const std::array<int64_t, 3>& strides, float* out, std::vector<CellRange>* cells = nullptr,
                        int cell = 8, ConsumedSlabs* consumed = nullptr);

/// The ranges of MacroGrid's fine cells: along an axis of n voxels there are
/// max(1, ⌈(n − 1)/cell⌉) cells, cell c spanning voxels [c·cell − 1, (c + 1)·cell + 1]
/// ∩ [0, n − 1] (a one-voxel apron). s is the float value the render samples; with
/// `gradientMax` (G), |∇s/G| is the float magnitude of the packed layout's components
/// (packValueGradients), without it +∞. Cell (cx, cy, cz) is at cx + cells_x·(cy + cells_y·cz).
std::vector<CellRange> cellRanges(const RawGrid& grid, double lo, double hi, std::optional<double> gradientMax,
                                  int cell);

}  // namespace ibatm
