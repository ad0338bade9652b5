/// @file native_voxels.h
/// @brief Calls a function with a RawGrid's voxels as a pointer to their native type.
#pragma once

#include "core/raw_grid.h"

#include <cstdint>

namespace ibatm {

/// f(const T* voxels) with T the grid's voxel type (uint8_t, uint16_t, int16_t, float,
/// double). The readers keep voxels aligned to their size (mapped_file.h).
template <class F>
void withNativeVoxels(const RawGrid& g, F&& f)
{
    const void* p = g.data.data();
    switch (g.type) {
    case VoxelType::UInt8: f(static_cast<const uint8_t*>(p)); break;
    case VoxelType::UInt16: f(static_cast<const uint16_t*>(p)); break;
    case VoxelType::Int16: f(static_cast<const int16_t*>(p)); break;
    case VoxelType::Float32: f(static_cast<const float*>(p)); break;
    case VoxelType::Float64: f(static_cast<const double*>(p)); break;
    }
}

}  // namespace ibatm
