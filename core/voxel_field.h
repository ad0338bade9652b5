/// @file voxel_field.h
/// @brief A float per voxel on a volume's grid, sampled trilinearly at box-local positions.
///
/// For measures that precompute a field once per volume in Measure::bind() (a regional
/// property, a resampled label mask) and read it at kNeedPosition sample positions. The
/// sample is computed in the caller's Real, so the float fast path and the float64
/// reference path differ only by rounding. Positions are box-local index coordinates,
/// [0, n−1] per axis, the coordinates of SegmentT::x/y/z; outside they are clamped.
/// A default VoxelField is one voxel of 0, so a measure that was never bound (a test
/// calling accumulate() directly) reads 0 everywhere instead of out of bounds.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ibatm {

struct VoxelField {
    std::array<int64_t, 3> dims{1, 1, 1};
    std::vector<float> values = {0.0f};  ///< x fastest

    /// The linear offset of voxel (i, j, k), in `Index` arithmetic (sample() reads with
    /// 32-bit offsets where they fit).
    template <class Index = int64_t>
    Index offset(Index i, Index j, Index k) const
    {
        return i + Index(dims[0]) * (j + Index(dims[1]) * k);
    }
    size_t index(int64_t i, int64_t j, int64_t k) const { return size_t(offset(i, j, k)); }

    template <class Real, class Index = int64_t>
    Real sample(Real x, Real y, Real z) const
    {
        Index i0[3], i1[3];
        Real f[3];
        const Real p[3] = {x, y, z};
        const float* __restrict data = values.data();
        for (int a = 0; a < 3; ++a) {
            const Real hi = Real(dims[a] - 1);
            const Real c = std::clamp(p[a], Real(0), hi);
            i0[a] = std::min(Index(c), Index(dims[a] - 1));
            i1[a] = std::min(Index(i0[a] + 1), Index(dims[a] - 1));
            f[a] = c - Real(i0[a]);
        }
        auto v = [&](int dx, int dy, int dz) {
            return Real(data[offset<Index>(dx ? i1[0] : i0[0], dy ? i1[1] : i0[1], dz ? i1[2] : i0[2])]);
        };
        const Real c00 = v(0, 0, 0) + f[0] * (v(1, 0, 0) - v(0, 0, 0));
        const Real c10 = v(0, 1, 0) + f[0] * (v(1, 1, 0) - v(0, 1, 0));
        const Real c01 = v(0, 0, 1) + f[0] * (v(1, 0, 1) - v(0, 0, 1));
        const Real c11 = v(0, 1, 1) + f[0] * (v(1, 1, 1) - v(0, 1, 1));
        const Real c0 = c00 + f[1] * (c10 - c00);
        const Real c1 = c01 + f[1] * (c11 - c01);
        return c0 + f[2] * (c1 - c0);
    }
};

struct Volume;

/// The normalised value s of every voxel centre of the volume's box (x fastest), for a
/// dense or an OpenVDB volume: the input of a precomputed regional property.
VoxelField voxelValues(const Volume& volume);

}  // namespace ibatm
