/// @file stencil_bounds.h
/// @brief The macro grid's gradient bounds of a dense volume whose ∇s/G is taken from the
/// voxels' stencil (GradientLayout::Stencil): one streaming pass, no per-voxel storage.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace ibatm {

class DenseField;

/// For each of cells[0] × cells[1] × cells[2] cells of `cell` voxels (x fastest), the
/// largest float |∇s/G| over the voxels [cell·c − 1, cell·c + cell + 1] of the box, with
/// the components DenseField::gradientComponent gives (the packed layout's bits). Reads
/// each voxel about 1 + 3/cell times; three normalised slabs per thread.
std::vector<float> cellGradientBounds(const DenseField& field, const std::array<int64_t, 3>& cells, int cell);

}  // namespace ibatm
