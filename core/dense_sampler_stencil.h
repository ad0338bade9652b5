/// @file dense_sampler_stencil.h
/// @brief s and ∇s/G at sample positions from the native voxels alone: the compact
/// gradient layout (GradientLayout::Stencil), with no storage beyond the volume.
///
/// SPEC §2's gradient at a voxel is numpy.gradient(s, edge_order=1): central differences
/// inside, one-sided on the faces, 0 along a single-voxel axis. Written with clamped
/// neighbours i− = max(i − 1, 0), i+ = min(i + 1, n − 1), every case is
/// (s[i+] − s[i−]) / ((i+ − i−)·h). Here that runs at the eight corners of the sample's
/// cell on the windowed native values (windowed(), lane_grid.h), scaled by
/// 1 / ((i+ − i−)·h·(hi − lo)·G), and the four channels are interpolated in y, z, then x,
/// as the packed layout's are. s is computed exactly as the value-only lane loop computes
/// it (the same corners, operations and order), so it has the same bits. A sample reads
/// 32 voxels (the 2 × 2 × 2 corners and their 24 outer neighbours): several times the
/// packed layout's four 32-byte loads, for a quarter to a sixteenth of its memory. The
/// lane loops (dense_sampler_stencil_avx512.h, _avx2.h) run these operations 16 lanes at
/// a time, with the same bits; this is their fallback and their reference.
#pragma once

#include "core/lane_grid.h"

#include <algorithm>
#include <cstdint>

namespace ibatm {

/// What the stencil needs beyond a LaneGrid: each axis' voxel count and true stride, and
/// the scales of a difference over one and two voxels.
struct StencilGrid {
    int32_t last[3];      ///< n − 1 per axis
    int32_t stride[3];    ///< 1, nx, nx·ny (for any n)
    float scale[3][3];    ///< [axis][i+ − i−]: 0, 1/(h·range·G), 1/(2h·range·G) (0 when G = 0)
};

/// s, ∇s/G at a box-local position (clamped to the box), from native voxels of type T.
/// `g` gives the cell (max, cellMax, strides as the value lanes use them) and window.
template <class T>
[[gnu::always_inline]] inline void stencilSample(const LaneGrid& g, const StencilGrid& st, float x, float y, float z,
                                                 float& s, float& gx, float& gy, float& gz)
{
    const T* __restrict v = static_cast<const T*>(g.voxels);
    x = std::min(std::max(x, 0.0f), g.max[0]);
    y = std::min(std::max(y, 0.0f), g.max[1]);
    z = std::min(std::max(z, 0.0f), g.max[2]);
    const int32_t c[3] = {std::min(int32_t(x), g.cellMax[0]), std::min(int32_t(y), g.cellMax[1]),
                          std::min(int32_t(z), g.cellMax[2])};
    const float fx = x - float(c[0]), fy = y - float(c[1]), fz = z - float(c[2]);
    auto w = [&](int32_t at) { return windowed(float(v[at]), g.lo, g.hi); };
    // Per axis, the two corner indices, their clamped neighbours' offsets and scales.
    int32_t at[3][2], lo[3][2], hi[3][2];
    float k[3][2];
    for (int a = 0; a < 3; ++a)
        for (int e = 0; e < 2; ++e) {
            const int32_t i = std::min(c[a] + e, st.last[a]);
            const int32_t im = std::max(i - 1, 0), ip = std::min(i + 1, st.last[a]);
            at[a][e] = i * st.stride[a];
            lo[a][e] = (im - i) * st.stride[a];
            hi[a][e] = (ip - i) * st.stride[a];
            k[a][e] = st.scale[a][ip - im];
        }
    // Corner (ex, ey, ez): value and the three scaled differences.
    float cs[2][2][2], cx[2][2][2], cy[2][2][2], cz[2][2][2];
    for (int ez = 0; ez < 2; ++ez)
        for (int ey = 0; ey < 2; ++ey)
            for (int ex = 0; ex < 2; ++ex) {
                const int32_t b = at[0][ex] + at[1][ey] + at[2][ez];
                cs[ez][ey][ex] = w(b);
                cx[ez][ey][ex] = (w(b + hi[0][ex]) - w(b + lo[0][ex])) * k[0][ex];
                cy[ez][ey][ex] = (w(b + hi[1][ey]) - w(b + lo[1][ey])) * k[1][ey];
                cz[ez][ey][ex] = (w(b + hi[2][ez]) - w(b + lo[2][ez])) * k[2][ez];
            }
    const float ux = 1.0f - fx, uy = 1.0f - fy, uz = 1.0f - fz;
    // y, then z, then x: the value lanes' order (a0 = corners (x0, z0), a1 = (x0, z1), …).
    auto interpolate = [&](const float (&q)[2][2][2]) {
        const float a0 = uy * q[0][0][0] + fy * q[0][1][0];
        const float a1 = uy * q[1][0][0] + fy * q[1][1][0];
        const float b0 = uy * q[0][0][1] + fy * q[0][1][1];
        const float b1 = uy * q[1][0][1] + fy * q[1][1][1];
        const float xa = uz * a0 + fz * a1;
        const float xb = uz * b0 + fz * b1;
        return ux * xa + fx * xb;
    };
    s = interpolate(cs) / g.range;
    gx = interpolate(cx);
    gy = interpolate(cy);
    gz = interpolate(cz);
}

}  // namespace ibatm
