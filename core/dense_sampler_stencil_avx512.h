/// @file dense_sampler_stencil_avx512.h
/// @brief AVX-512 stencil gradients (GradientLayout::Stencil) of 16 lanes: s and ∇s/G from
/// the native voxels by gathers, the operations of stencilSample (dense_sampler_stencil.h)
/// lane for lane, so both give the same bits.
///
/// Of a sample's 32 voxels, the 16 of its four corner rows along x (the corners and
/// their outer x neighbours) are read per row as one element of 8-bit voxels, one 64-bit
/// element of 16-bit ones, two 64-bit pairs of floats (RowsX16); the 16 outer neighbours
/// along y and z are x-neighbour pairs (NativePairs). That is 12 elements a sample for 8-
/// and 16-bit voxels, 16 for floats (20 for all with the x neighbours read singly).
/// The faces' clamped neighbours are offsets like any other: a neighbour clamped onto its
/// corner reads that corner, and the difference's scale is the one for its span.
#pragma once

#if defined(__AVX512F__)

#include "core/dense_sampler_avx512.h"
#include "core/dense_sampler_stencil.h"
#include "core/lane_grid.h"

#include <immintrin.h>

#include <cstdint>
#include <type_traits>

namespace ibatm::avx512 {

/// One axis' stencil for a row: offsets (from the lower corner) of the outer neighbours
/// below corner 0 (m) and above corner 1 (p), and the scales of the two corners'
/// differences, scale[i+ − i−] (stencilSample's k[a][0] and k[a][1]).
struct StencilAxis16 {
    __m512i m, p;
    __m512 k0, k1;
};

[[gnu::always_inline]] inline StencilAxis16 stencilAxis16(__m512i c, int32_t last, int32_t stride, __m512 scales)
{
    const __m512i n = _mm512_set1_epi32(last), one = _mm512_set1_epi32(1);
    const __m512i i1 = _mm512_min_epi32(_mm512_add_epi32(c, one), n);                       // corner 1
    const __m512i im = _mm512_max_epi32(_mm512_sub_epi32(c, one), _mm512_setzero_si512());  // below corner 0
    const __m512i ip = _mm512_min_epi32(_mm512_add_epi32(i1, one), n);                      // above corner 1
    const __m512i s = _mm512_set1_epi32(stride);
    return {_mm512_mullo_epi32(_mm512_sub_epi32(im, c), s), _mm512_mullo_epi32(_mm512_sub_epi32(ip, c), s),
            _mm512_permutexvar_ps(_mm512_sub_epi32(i1, im), scales),
            _mm512_permutexvar_ps(_mm512_sub_epi32(ip, c), scales)};
}

/// A corner row's four voxels along x, windowed: below x0 (m), x0 (v), x1 (w), above x1 (p).
struct RowX16 {
    __m512 m, v, w, p;
};

/// Reads the corner rows of a row of 16 samples along x. In the volume's inside the four
/// voxels are contiguous from m; on a face a neighbour is clamped onto its corner, so
/// where each voxel sits from m differs by lane. 8- and 16-bit voxels: the four as one
/// 32- or 64-bit element from m (read past the row's end stays within VoxelBytes::kSlack),
/// each shifted out by its lane's place. Floats: the pairs from m and up to p, the
/// corners picked from them on the faces.
template <class T>
struct RowsX16 {
    [[gnu::always_inline]] RowsX16(const StencilAxis16& ax, const NativePairs<T>& pairs) : mAx(ax), mPairs(pairs)
    {
        const __m512i zero = _mm512_setzero_si512(), one = _mm512_set1_epi32(1);
        mLow = _mm512_cmpeq_epi32_mask(ax.m, zero);  // x0 is the first voxel: m is x0
        mHigh = _mm512_cmpeq_epi32_mask(ax.p, one);  // x1 is the last voxel: p is x1
        const __m512i v = _mm512_sub_epi32(zero, ax.m), w = _mm512_add_epi32(v, one),
                      p = _mm512_sub_epi32(ax.p, ax.m);  // places from m
        if constexpr (sizeof(T) == 2) {
            auto bits = [](__m512i place, int half) {
                const __m256i h = half ? _mm512_extracti64x4_epi64(place, 1) : _mm512_castsi512_si256(place);
                return _mm512_slli_epi64(_mm512_cvtepu32_epi64(h), 4);
            };
            mShift[0][0] = bits(v, 0), mShift[0][1] = bits(v, 1);
            mShift[1][0] = bits(w, 0), mShift[1][1] = bits(w, 1);
            mShift[2][0] = bits(p, 0), mShift[2][1] = bits(p, 1);
        } else if constexpr (sizeof(T) == 1) {
            mShift[0][0] = _mm512_slli_epi32(v, 3);
            mShift[1][0] = _mm512_slli_epi32(w, 3);
            mShift[2][0] = _mm512_slli_epi32(p, 3);
        }
    }

    [[gnu::always_inline]] RowX16 operator()(const void* v, __m512i r) const
    {
        const __m512i from = _mm512_add_epi32(r, mAx.m);
        RowX16 x;
        if constexpr (std::is_same_v<T, float>) {
            __m512 a1, b0;
            mPairs(v, from, x.m, a1);
            mPairs(v, _mm512_sub_epi32(_mm512_add_epi32(r, mAx.p), _mm512_set1_epi32(1)), b0, x.p);
            x.v = _mm512_mask_blend_ps(mLow, a1, x.m);
            x.w = _mm512_mask_blend_ps(mHigh, b0, x.p);
            return x;
        } else if constexpr (sizeof(T) == 2) {
            const __m512i q0 = _mm512_i32gather_epi64(_mm512_castsi512_si256(from), v, 2);
            const __m512i q1 = _mm512_i32gather_epi64(_mm512_extracti64x4_epi64(from, 1), v, 2);
            // The low 32 bits of each 64-bit lane of both halves, in lane order.
            const __m512i even = _mm512_set_epi32(30, 28, 26, 24, 22, 20, 18, 16, 14, 12, 10, 8, 6, 4, 2, 0);
            auto voxel = [&](__m512i a, __m512i b) {
                const __m512i e = _mm512_permutex2var_epi32(a, even, b);
                if constexpr (std::is_same_v<T, int16_t>) return _mm512_srai_epi32(_mm512_slli_epi32(e, 16), 16);
                return _mm512_and_si512(e, _mm512_set1_epi32(0xffff));
            };
            auto at = [&](int k) {
                return voxel(_mm512_srlv_epi64(q0, mShift[k][0]), _mm512_srlv_epi64(q1, mShift[k][1]));
            };
            x.m = window(voxel(q0, q1)), x.v = window(at(0)), x.w = window(at(1)), x.p = window(at(2));
            return x;
        } else {
            static_assert(std::is_same_v<T, uint8_t>);
            const __m512i q = _mm512_i32gather_epi32(from, v, 1);
            const __m512i mask = _mm512_set1_epi32(0xff);
            auto at = [&](int k) { return _mm512_and_si512(_mm512_srlv_epi32(q, mShift[k][0]), mask); };
            x.m = window(_mm512_and_si512(q, mask)), x.v = window(at(0)), x.w = window(at(1)), x.p = window(at(2));
            return x;
        }
    }

private:
    [[gnu::always_inline]] __m512 window(__m512i i) const { return mPairs.window(_mm512_cvtepi32_ps(i)); }

    const StencilAxis16& mAx;
    const NativePairs<T>& mPairs;
    __mmask16 mLow, mHigh;
    __m512i mShift[3][2];  ///< bit shifts of v, w, p from m (per 64-bit half for 16-bit voxels)
};

/// (1 − f)-weighted trilinear interpolation of the eight corners q[x][y][z], in y, z, then x
/// (stencilSample's interpolate; g = 1 − f).
struct Weights16 {
    __m512 fx, fy, fz, gx, gy, gz;

    [[gnu::always_inline]] __m512 operator()(__m512 q000, __m512 q010, __m512 q001, __m512 q011, __m512 q100,
                                             __m512 q110, __m512 q101, __m512 q111) const
    {
        const __m512 a0 = lerp(gy, q000, fy, q010), a1 = lerp(gy, q001, fy, q011);
        const __m512 b0 = lerp(gy, q100, fy, q110), b1 = lerp(gy, q101, fy, q111);
        const __m512 xa = lerp(gz, a0, fz, a1), xb = lerp(gz, b0, fz, b1);
        return lerp(gx, xa, fx, xb);
    }
};

/// s and ∇s/G at every lane's samples i < n, each into its [i·16 + r] block, from native
/// voxels of type T (g: the value lanes' grid; st: the stencil's axes and scales).
/// Out of line, like the other lane functions (dense_sampler_avx512.h).
template <class T>
[[gnu::noinline]] void stencilAcross16(const LaneGrid& g, const StencilGrid& st, const Lanes16& l, int n, float* s,
                                       float* gx, float* gy, float* gz)
{
    const void* v = g.voxels;
    const __m512 one = _mm512_set1_ps(1.0f), range = _mm512_set1_ps(g.range);
    const __m512i sY = _mm512_set1_epi32(g.strideY), sZ = _mm512_set1_epi32(g.strideZ);
    const NativePairs<T> pairs{_mm512_set1_ps(g.lo), _mm512_set1_ps(g.hi), {}};
    __m512 scales[3];
    for (int a = 0; a < 3; ++a) scales[a] = _mm512_maskz_loadu_ps(0x7, st.scale[a]);
    // Each row is located kPrefetchAhead rows before it is sampled, and the 12 voxel rows
    // of its stencil prefetched then (RowsAhead's ring, with the per-axis indices the
    // stencil needs): the four corner rows and those below and above them in y and z,
    // which missed the cache most (the first gathers of the y and z neighbours took a
    // quarter of the loop's time at 256³).
    Cells16 ring[kPrefetchAhead];
    const int64_t sy = int64_t(sizeof(T)) * g.strideY, sz = int64_t(sizeof(T)) * g.strideZ;
    const int64_t rows[12] = {0, sy, sz, sy + sz, -sz, sy - sz, 2 * sz, sy + 2 * sz, -sy, sz - sy, 2 * sy, 2 * sy + sz};
    for (int i = 0; i < kPrefetchAhead && i < n; ++i) ring[i] = locate16(g, l, i);
    for (int i = 0; i < n; ++i) {
        Cells16& slot = ring[i % kPrefetchAhead];
        const Cells16 c = slot;
        slot = locate16(g, l, i + kPrefetchAhead);
        // In the loop itself: GCC dropped these prefetches from a lambda (as it drops a
        // function's that only prefetches, see RowsAhead).
        alignas(64) int32_t ahead[16];
        _mm512_store_si512(ahead, slot.b);
        for (int j : {0, 3, 12, 15}) {  // the corners of the 4 × 4 pixel block
            const char* p = static_cast<const char*>(v) + int64_t(sizeof(T)) * ahead[j];
            for (const int64_t row : rows) _mm_prefetch(p + row, _MM_HINT_T0);
        }

        const StencilAxis16 ax = stencilAxis16(c.ix, st.last[0], 1, scales[0]);
        const StencilAxis16 ay = stencilAxis16(c.iy, st.last[1], st.stride[1], scales[1]);
        const StencilAxis16 az = stencilAxis16(c.iz, st.last[2], st.stride[2], scales[2]);
        // The corner rows (suffix yz) along x: v at x0, w at x1, and their outer neighbours.
        const __m512i r00 = c.b, r10 = _mm512_add_epi32(c.b, sY), r01 = _mm512_add_epi32(c.b, sZ),
                      r11 = _mm512_add_epi32(r10, sZ);
        const RowsX16<T> rowsX(ax, pairs);
        const RowX16 x00 = rowsX(v, r00), x10 = rowsX(v, r10), x01 = rowsX(v, r01), x11 = rowsX(v, r11);
        const __m512 v00 = x00.v, w00 = x00.w, v10 = x10.v, w10 = x10.w, v01 = x01.v, w01 = x01.w, v11 = x11.v,
                     w11 = x11.w;
        const Weights16 wt{c.fx, c.fy, c.fz, _mm512_sub_ps(one, c.fx), _mm512_sub_ps(one, c.fy),
                           _mm512_sub_ps(one, c.fz)};
        const int k = i * 16;
        _mm512_storeu_ps(s + k, _mm512_div_ps(wt(v00, v10, v01, v11, w00, w10, w01, w11), range));

        auto d0 = [](__m512 up, __m512 below, __m512 k0) { return _mm512_mul_ps(_mm512_sub_ps(up, below), k0); };
        auto dx0 = [&](const RowX16& x) { return d0(x.w, x.m, ax.k0); };
        auto dx1 = [&](const RowX16& x) { return d0(x.p, x.v, ax.k1); };
        _mm512_storeu_ps(gx + k, wt(dx0(x00), dx0(x10), dx0(x01), dx0(x11), dx1(x00), dx1(x10), dx1(x01), dx1(x11)));

        // y: the pairs below y0 and above y1, at z0 and z1.
        __m512 mv0, mw0, mv1, mw1, pv0, pw0, pv1, pw1;  // m/p: below/above; v/w: x0/x1; z suffix
        pairs(v, _mm512_add_epi32(r00, ay.m), mv0, mw0);
        pairs(v, _mm512_add_epi32(r01, ay.m), mv1, mw1);
        pairs(v, _mm512_add_epi32(r00, ay.p), pv0, pw0);
        pairs(v, _mm512_add_epi32(r01, ay.p), pv1, pw1);
        _mm512_storeu_ps(gy + k, wt(d0(v10, mv0, ay.k0), d0(pv0, v00, ay.k1), d0(v11, mv1, ay.k0),
                                    d0(pv1, v01, ay.k1), d0(w10, mw0, ay.k0), d0(pw0, w00, ay.k1),
                                    d0(w11, mw1, ay.k0), d0(pw1, w01, ay.k1)));

        // z: the pairs below z0 and above z1, at y0 and y1 (suffix y).
        pairs(v, _mm512_add_epi32(r00, az.m), mv0, mw0);
        pairs(v, _mm512_add_epi32(r10, az.m), mv1, mw1);
        pairs(v, _mm512_add_epi32(r00, az.p), pv0, pw0);
        pairs(v, _mm512_add_epi32(r10, az.p), pv1, pw1);
        _mm512_storeu_ps(gz + k, wt(d0(v01, mv0, az.k0), d0(v11, mv1, az.k0), d0(pv0, v00, az.k1),
                                    d0(pv1, v10, az.k1), d0(w01, mw0, az.k0), d0(w11, mw1, az.k0),
                                    d0(pw0, w00, az.k1), d0(pw1, w10, az.k1)));
    }
}

}  // namespace ibatm::avx512

#endif
