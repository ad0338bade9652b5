/// @file dense_sampler_avx2.h
/// @brief AVX2 trilinear sampling of 16 lanes (two halves of 8): values with two
/// x-neighbours per gathered element, values and gradients from the packed layout.
///
/// For CPUs with AVX2 but not AVX-512. GCC does not turn the portable lane loop
/// (DenseSampler::valuesAcrossPortable) into AVX2 gathers under its generic tuning, so
/// a build for such a machine sampled one lane at a time: 163 ms for the peers' view
/// on one core of this machine, 2.3 times the AVX-512 path (results/bench/README.md).
/// As there, each corner pair {v[b], v[b + 1]} is one 64-bit element of a gather, the
/// corner lanes of the 4 × 4 pixel block are prefetched a few samples ahead, and the
/// arithmetic is the portable path's, operation for operation (no FMA), so all three
/// give the same bits (tests/unit/dense_sampler_test.cpp).
#pragma once

#if defined(__AVX2__)

#include "core/lane_grid.h"

#include <immintrin.h>

#include <cstdint>
#include <initializer_list>
#include <type_traits>

namespace ibatm::avx2 {

/// Eight lanes' positions (half of DenseSampler::Lanes), in registers.
struct Lanes8 {
    __m256 bx, by, bz, dx, dy, dz;
    __m256i k;
};

inline Lanes8 loadLanes8(const float* bx, const float* by, const float* bz, const float* dx, const float* dy,
                         const float* dz, const int32_t* k)
{
    return {_mm256_loadu_ps(bx), _mm256_loadu_ps(by), _mm256_loadu_ps(bz), _mm256_loadu_ps(dx),
            _mm256_loadu_ps(dy), _mm256_loadu_ps(dz), _mm256_loadu_si256(reinterpret_cast<const __m256i*>(k))};
}

/// A row of 8 samples located: lower-corner voxel offsets, each axis' lower-corner index
/// (for the stencil layout; dead once inlined for the packed one) and fractions.
struct Cells8 {
    __m256i b, ix, iy, iz;
    __m256 fx, fy, fz;
};

/// Sample i of eight lanes, clamped to the box: the portable DenseSampler::locate.
[[gnu::always_inline]] inline Cells8 locate8(const LaneGrid& g, const Lanes8& l, int i)
{
    const __m256 u = _mm256_cvtepi32_ps(_mm256_add_epi32(l.k, _mm256_set1_epi32(i)));
    auto axis = [&](__m256 b, __m256 d, int a, __m256i& cell) {
        const __m256 p = _mm256_min_ps(_mm256_max_ps(_mm256_add_ps(b, _mm256_mul_ps(u, d)), _mm256_setzero_ps()),
                                       _mm256_set1_ps(g.max[a]));
        cell = _mm256_min_epi32(_mm256_cvttps_epi32(p), _mm256_set1_epi32(g.cellMax[a]));
        return _mm256_sub_ps(p, _mm256_cvtepi32_ps(cell));
    };
    Cells8 c;
    c.fx = axis(l.bx, l.dx, 0, c.ix);
    c.fy = axis(l.by, l.dy, 1, c.iy);
    c.fz = axis(l.bz, l.dz, 2, c.iz);
    c.b = _mm256_add_epi32(c.ix, _mm256_add_epi32(_mm256_mullo_epi32(c.iy, _mm256_set1_epi32(g.strideY)),
                                                  _mm256_mullo_epi32(c.iz, _mm256_set1_epi32(g.strideZ))));
    return c;
}

/// wa·a + wb·c, multiplied and added separately (the portable path's rounding).
[[gnu::always_inline]] inline __m256 lerp(__m256 wa, __m256 a, __m256 wb, __m256 c)
{
    return _mm256_add_ps(_mm256_mul_ps(wa, a), _mm256_mul_ps(wb, c));
}

/// s at a located row of 8 samples of native voxels of type T: the four corner pairs as
/// gathers (floats: two 64-bit gathers of four per pair; 16- and 8-bit voxels: one 32-bit
/// gather of eight), split into x-low and x-high corners, windowed (windowed(),
/// lane_grid.h; only shifted where Clamp is false: every voxel in the window), interpolated
/// in y, z, then x, and divided by the window's range.
template <class T, bool Clamp = true>
[[gnu::always_inline]] inline __m256 valueRow8(const LaneGrid& g, const Cells8& c)
{
    const __m256 wLo = _mm256_set1_ps(g.lo), wHi = _mm256_set1_ps(g.hi);
    auto window = [&](__m256 x) {
        if constexpr (!Clamp) return _mm256_sub_ps(x, wLo);
        return _mm256_sub_ps(_mm256_min_ps(_mm256_max_ps(x, wLo), wHi), wLo);
    };
    auto pairs = [&](__m256i at, __m256& lo, __m256& hi) {
        if constexpr (std::is_same_v<T, float>) {
            const double* pairsAt = static_cast<const double*>(g.voxels);
            // {v[b0], v[b0 + 1], v[b1], v[b1 + 1] | v[b2], …} for lanes 0–3, then 4–7.
            const __m256 p0 = _mm256_castpd_ps(_mm256_i32gather_pd(pairsAt, _mm256_castsi256_si128(at), 4));
            const __m256 p1 = _mm256_castpd_ps(_mm256_i32gather_pd(pairsAt, _mm256_extracti128_si256(at, 1), 4));
            // Lanes {0, 1, 4, 5 | 2, 3, 6, 7}, then the 64-bit blocks back in lane order.
            const __m256 even = _mm256_shuffle_ps(p0, p1, _MM_SHUFFLE(2, 0, 2, 0));
            const __m256 odd = _mm256_shuffle_ps(p0, p1, _MM_SHUFFLE(3, 1, 3, 1));
            lo = _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(even), _MM_SHUFFLE(3, 1, 2, 0)));
            hi = _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(odd), _MM_SHUFFLE(3, 1, 2, 0)));
        } else {
            const __m256i p = _mm256_i32gather_epi32(static_cast<const int*>(g.voxels), at, int(sizeof(T)));
            if constexpr (std::is_same_v<T, uint16_t>) {
                lo = _mm256_cvtepi32_ps(_mm256_and_si256(p, _mm256_set1_epi32(0xffff)));
                hi = _mm256_cvtepi32_ps(_mm256_srli_epi32(p, 16));
            } else if constexpr (std::is_same_v<T, int16_t>) {
                lo = _mm256_cvtepi32_ps(_mm256_srai_epi32(_mm256_slli_epi32(p, 16), 16));
                hi = _mm256_cvtepi32_ps(_mm256_srai_epi32(p, 16));
            } else {
                static_assert(std::is_same_v<T, uint8_t>);
                lo = _mm256_cvtepi32_ps(_mm256_and_si256(p, _mm256_set1_epi32(0xff)));
                hi = _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(p, 8), _mm256_set1_epi32(0xff)));
            }
        }
        lo = window(lo);
        hi = window(hi);
    };
    const __m256 one = _mm256_set1_ps(1.0f);
    const __m256i sY = _mm256_set1_epi32(g.strideY), sZ = _mm256_set1_epi32(g.strideZ);
    __m256 v00, w00, v10, w10, v01, w01, v11, w11;  // v: x-low, w: x-high; yz suffix
    pairs(c.b, v00, w00);
    pairs(_mm256_add_epi32(c.b, sY), v10, w10);
    pairs(_mm256_add_epi32(c.b, sZ), v01, w01);
    pairs(_mm256_add_epi32(c.b, _mm256_add_epi32(sZ, sY)), v11, w11);
    const __m256 gx = _mm256_sub_ps(one, c.fx), gy = _mm256_sub_ps(one, c.fy), gz = _mm256_sub_ps(one, c.fz);
    const __m256 a0 = lerp(gy, v00, c.fy, v10), a1 = lerp(gy, v01, c.fy, v11);
    const __m256 b0 = lerp(gy, w00, c.fy, w10), b1 = lerp(gy, w01, c.fy, w11);
    const __m256 xa = lerp(gz, a0, c.fz, a1), xb = lerp(gz, b0, c.fz, b1);
    return _mm256_div_ps(lerp(gx, xa, c.fx, xb), _mm256_set1_ps(g.range));
}

/// Samples ahead on the rays whose voxels are prefetched (as in the AVX-512 path).
inline constexpr int kPrefetchAhead = 8;

/// Prefetches the four corner rows of lanes j and j + 3 of a half at sample i + ahead:
/// lanes 0 and 3 of the first half, 4 and 7 of the second are the 4 × 4 block's corners.
/// `voxel` bytes make one voxel's record at `base` (the native type's size, or 16: packed).
[[gnu::always_inline]] inline void prefetchCorners(const LaneGrid& g, const Lanes8& l, int i, int j,
                                                   const void* base, int64_t voxel)
{
    alignas(32) int32_t ahead[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(ahead), locate8(g, l, i + kPrefetchAhead).b);
    const int64_t sy = voxel * g.strideY, sz = voxel * g.strideZ;
    for (const int lane : {j, j + 3}) {
        const char* p = static_cast<const char*>(base) + voxel * ahead[lane];
        _mm_prefetch(reinterpret_cast<const char*>(p), _MM_HINT_T0);
        _mm_prefetch(reinterpret_cast<const char*>(p + sy), _MM_HINT_T0);
        _mm_prefetch(reinterpret_cast<const char*>(p + sz), _MM_HINT_T0);
        _mm_prefetch(reinterpret_cast<const char*>(p + sy + sz), _MM_HINT_T0);
    }
}

// Out of line, like the AVX-512 lane functions (see there): how GCC inlines the
// kernel's packet loop should not decide the gather loops' register allocation.
/// out[i·16 + r] = s at lane r's sample i, i < n, for the 16 lanes lo (0–7) and hi (8–15),
/// from native voxels of type T (Clamp: valueRow8).
template <class T, bool Clamp = true>
[[gnu::noinline]] void valuesAcross16(const LaneGrid& g, const Lanes8& lo, const Lanes8& hi, int n, float* out)
{
    for (int i = 0; i < n; ++i) {
        prefetchCorners(g, lo, i, 0, g.voxels, sizeof(T));
        prefetchCorners(g, hi, i, 4, g.voxels, sizeof(T));
        _mm256_storeu_ps(out + i * 16, valueRow8<T, Clamp>(g, locate8(g, lo, i)));
        _mm256_storeu_ps(out + i * 16 + 8, valueRow8<T, Clamp>(g, locate8(g, hi, i)));
    }
}

/// {s, ∇s/G} of the eight lanes of a located row from the packed layout (g.voxels),
/// lane j's at r[4j..4j + 4): per lane, the four 32-byte corner pairs, interpolated in
/// y, z, then x as DenseSampler::interpolatePacked does (the same operations, so the
/// same bits).
[[gnu::always_inline]] inline void packedRow8(const LaneGrid& g, const Cells8& c, float* r)
{
    alignas(32) int32_t b[8];
    alignas(32) float fx[8], fy[8], fz[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(b), c.b);
    _mm256_store_ps(fx, c.fx), _mm256_store_ps(fy, c.fy), _mm256_store_ps(fz, c.fz);
    const int64_t sy = 4 * int64_t(g.strideY), sz = 4 * int64_t(g.strideZ);
    for (int j = 0; j < 8; ++j) {
        const float* p = g.records() + 4 * int64_t(b[j]);
        const __m256 wy = _mm256_set1_ps(fy[j]), vy = _mm256_set1_ps(1.0f - fy[j]);
        const __m256 wz = _mm256_set1_ps(fz[j]), vz = _mm256_set1_ps(1.0f - fz[j]);
        const __m256 y0 = lerp(vy, _mm256_loadu_ps(p), wy, _mm256_loadu_ps(p + sy));
        const __m256 y1 = lerp(vy, _mm256_loadu_ps(p + sz), wy, _mm256_loadu_ps(p + sz + sy));
        const __m256 yz = lerp(vz, y0, wz, y1);
        const __m128 x = _mm_add_ps(_mm_mul_ps(_mm_set1_ps(1.0f - fx[j]), _mm256_castps256_ps128(yz)),
                                    _mm_mul_ps(_mm_set1_ps(fx[j]), _mm256_extractf128_ps(yz, 1)));
        _mm_store_ps(r + 4 * j, x);
    }
}

/// s and ∇s/G at every lane's samples i < n from the packed {s, ∇s/G} layout (g.voxels),
/// each into its [i·16 + r] block, for the 16 lanes lo (0–7) and hi (8–15).
[[gnu::noinline]] inline void valuesAndGradientsAcross16(const LaneGrid& g, const Lanes8& lo, const Lanes8& hi, int n, float* s,
                                       float* gx, float* gy, float* gz)
{
    alignas(32) float r[16 * 4];  // lane j's {s, ∇s/G} at r[4j..4j + 4)
    for (int i = 0; i < n; ++i) {
        prefetchCorners(g, lo, i, 0, g.voxels, 16);
        prefetchCorners(g, hi, i, 4, g.voxels, 16);
        packedRow8(g, locate8(g, lo, i), r);
        packedRow8(g, locate8(g, hi, i), r + 32);
        // Four lanes' records at a time, transposed into the channels.
        for (int q = 0; q < 4; ++q) {
            __m128 a = _mm_load_ps(r + 16 * q), b = _mm_load_ps(r + 16 * q + 4), c = _mm_load_ps(r + 16 * q + 8),
                   d = _mm_load_ps(r + 16 * q + 12);
            _MM_TRANSPOSE4_PS(a, b, c, d);
            const int k = i * 16 + 4 * q;
            _mm_storeu_ps(s + k, a), _mm_storeu_ps(gx + k, b), _mm_storeu_ps(gy + k, c), _mm_storeu_ps(gz + k, d);
        }
    }
}

}  // namespace ibatm::avx2

#endif
