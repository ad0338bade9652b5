/// @file voxel_field_avx512.h
/// @brief VoxelField::sample<float, int32_t> at 16 positions with AVX-512.
///
/// Each x-neighbour pair {v[b], v[b + 1]} is one 64-bit gather element, so a row of 16
/// samples takes eight 8-wide gathers instead of eight 16-wide ones (gathers cost by the
/// element on this class of CPU; PairGather, dense_sampler_avx512.h). The arithmetic is sample()'s,
/// operation for operation and in its order, so the bits are the same
/// (LanePathMatchesSegmentPathBitForBit, tests/unit/measures_test.cpp).
#pragma once

#if defined(__AVX512F__)

#include "core/dense_sampler_avx512.h"
#include "core/voxel_field.h"

#include <immintrin.h>

#include <cstdint>

namespace ibatm::avx512 {

/// out[l] = field.sample<float, int32_t>(x[l], y[l], z[l]), l < 16. Needs dims[0] ≥ 2:
/// a lane on the far x face reads the pair that ends at its voxel, never past the array.
inline void fieldValues16(const VoxelField& field, const float* x, const float* y, const float* z, float* out)
{
    const float* p[3] = {x, y, z};
    const __m512i one = _mm512_set1_epi32(1);
    __m512i i0[3], i1[3], last[3];
    __m512 f[3];
    for (int a = 0; a < 3; ++a) {
        const __m512 v = _mm512_loadu_ps(p[a]);
        const __m512 zero = _mm512_setzero_ps(), hi = _mm512_set1_ps(float(field.dims[a] - 1));
        // std::clamp(v, 0, hi): v < 0 gives 0, hi < v gives hi, anything else v itself.
        __m512 c = _mm512_mask_mov_ps(v, _mm512_cmp_ps_mask(v, zero, _CMP_LT_OQ), zero);
        c = _mm512_mask_mov_ps(c, _mm512_cmp_ps_mask(hi, v, _CMP_LT_OQ), hi);
        last[a] = _mm512_set1_epi32(int32_t(field.dims[a] - 1));
        i0[a] = _mm512_min_epi32(_mm512_cvttps_epi32(c), last[a]);
        i1[a] = _mm512_min_epi32(_mm512_add_epi32(i0[a], one), last[a]);
        f[a] = _mm512_sub_ps(c, _mm512_cvtepi32_ps(i0[a]));
    }
    const __m512i d0 = _mm512_set1_epi32(int32_t(field.dims[0])), d1 = _mm512_set1_epi32(int32_t(field.dims[1]));
    // VoxelField::offset<int32_t>: i + d0·(j + d1·k).
    auto offset = [&](__m512i i, __m512i j, __m512i k) {
        return _mm512_add_epi32(i, _mm512_mullo_epi32(d0, _mm512_add_epi32(j, _mm512_mullo_epi32(d1, k))));
    };
    // On the far x face i1 = i0: those lanes take the pair's high element for both corners.
    const __mmask16 face = _mm512_cmpeq_epi32_mask(i0[0], last[0]);
    const __m512i pairX = _mm512_mask_sub_epi32(i0[0], face, i0[0], one);
    const PairGather pairs;
    auto corners = [&](__m512i j, __m512i k, __m512& v0, __m512& v1) {
        __m512 lo;
        pairs(field.values.data(), offset(pairX, j, k), lo, v1);
        v0 = _mm512_mask_mov_ps(lo, face, v1);
    };
    __m512 v000, v100, v010, v110, v001, v101, v011, v111;
    corners(i0[1], i0[2], v000, v100);
    corners(i1[1], i0[2], v010, v110);
    corners(i0[1], i1[2], v001, v101);
    corners(i1[1], i1[2], v011, v111);
    // a + t·(b − a), multiplied and added separately as in sample().
    auto lerp = [](__m512 a, __m512 b, __m512 t) { return _mm512_add_ps(a, _mm512_mul_ps(t, _mm512_sub_ps(b, a))); };
    const __m512 c0 = lerp(lerp(v000, v100, f[0]), lerp(v010, v110, f[0]), f[1]);
    const __m512 c1 = lerp(lerp(v001, v101, f[0]), lerp(v011, v111, f[0]), f[1]);
    _mm512_storeu_ps(out, lerp(c0, c1, f[2]));
}

}  // namespace ibatm::avx512

#endif
