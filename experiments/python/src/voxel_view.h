/// @file voxel_view.h
/// @brief A numpy array's memory as a grid's bytes, without a copy, where that is safe.
///
/// The samplers read up to VoxelBytes::kSlack bytes past the last voxel (and ignore
/// them), so a view needs those bytes readable. Memory is mapped by whole pages: the
/// slack is readable when it lies in the page of the array's last byte, or inside a
/// buffer that holds the array (an array or buffer object on its `base` chain). The
/// layout must also be the grid's as it is: C-contiguous [z, y, x] (x fastest), host
/// byte order, aligned to the voxel size.
#pragma once

#include "core/raw_grid.h"

#include <pybind11/numpy.h>

#include <string>

namespace ibatm::python {

/// Why `array` (3-d, [z, y, x], one of the voxel types) cannot be viewed, or "" when it can.
std::string whyNotViewable(const pybind11::array& array);

/// A view of the array's voxels that keeps the array alive (and releases it with the
/// GIL taken, from whichever thread drops the last copy). Only when whyNotViewable is "".
VoxelBytes viewVoxels(const pybind11::array& array);

}  // namespace ibatm::python
