/// @file lane_grid.h
/// @brief What the SIMD lane loops (dense_sampler_avx2.h, dense_sampler_avx512.h) need
/// of a DenseSampler whose x stride is 1.
#pragma once

#include <cstdint>

namespace ibatm {

struct LaneGrid {
    const float* voxels;       ///< the array read: the values, or the packed {s, ∇s/G} records
    float max[3];              ///< the largest index coordinate along each axis
    int32_t cellMax[3];        ///< the largest lower-corner index along each axis
    int32_t strideY, strideZ;  ///< of that array, in voxels (records)
};

}  // namespace ibatm
