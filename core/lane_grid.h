/// @file lane_grid.h
/// @brief What the SIMD lane loops (dense_sampler_avx2.h, dense_sampler_avx512.h) need
/// of a DenseSampler whose x stride is 1.
#pragma once

#include <cstdint>

namespace ibatm {

struct LaneGrid {
    const void* voxels;        ///< the array read: the native voxels, or the packed {s, ∇s/G} records
    float max[3];              ///< the largest index coordinate along each axis
    int32_t cellMax[3];        ///< the largest lower-corner index along each axis
    int32_t strideY, strideZ;  ///< of that array, in voxels (records)
    /// The value window of native voxels as floats: s = windowed(v) / range.
    float lo = 0, hi = 1, range = 1;

    const float* records() const { return static_cast<const float*>(voxels); }
};

/// A native voxel value v as the samplers interpolate it: clamped to [lo, hi], NaN to lo
/// (the operand order of the SIMD max and min), minus lo. Interpolating these and dividing
/// by hi − lo is SPEC §1's clamp((v − lo)/(hi − lo), 0, 1) interpolated, up to rounding:
/// NaN → 0, +Inf → 1, −Inf → 0.
[[gnu::always_inline]] inline float windowed(float v, float lo, float hi)
{
    const float t = v > lo ? v : lo;  // _mm512_max_ps(v, lo)
    return (t < hi ? t : hi) - lo;    // _mm512_min_ps(t, hi) − lo
}

}  // namespace ibatm
