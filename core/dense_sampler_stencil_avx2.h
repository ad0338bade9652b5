/// @file dense_sampler_stencil_avx2.h
/// @brief AVX2 stencil gradients (GradientLayout::Stencil) of 16 lanes in two halves of 8:
/// the gathers, prefetches and operations of the AVX-512 path
/// (dense_sampler_stencil_avx512.h), so the same bits as stencilSample
/// (dense_sampler_stencil.h), for CPUs without AVX-512.
#pragma once

#if defined(__AVX2__)

#include "core/dense_sampler_avx2.h"
#include "core/dense_sampler_stencil.h"
#include "core/lane_grid.h"

#include <immintrin.h>

#include <cstdint>
#include <type_traits>

namespace ibatm::avx2 {

/// One axis' outer-neighbour offsets and difference scales (avx512::StencilAxis16).
struct StencilAxis8 {
    __m256i m, p;
    __m256 k0, k1;
};

[[gnu::always_inline]] inline StencilAxis8 stencilAxis8(__m256i c, int32_t last, int32_t stride, __m256 scales)
{
    const __m256i n = _mm256_set1_epi32(last), one = _mm256_set1_epi32(1);
    const __m256i i1 = _mm256_min_epi32(_mm256_add_epi32(c, one), n);
    const __m256i im = _mm256_max_epi32(_mm256_sub_epi32(c, one), _mm256_setzero_si256());
    const __m256i ip = _mm256_min_epi32(_mm256_add_epi32(i1, one), n);
    const __m256i s = _mm256_set1_epi32(stride);
    return {_mm256_mullo_epi32(_mm256_sub_epi32(im, c), s), _mm256_mullo_epi32(_mm256_sub_epi32(ip, c), s),
            _mm256_permutevar8x32_ps(scales, _mm256_sub_epi32(i1, im)),
            _mm256_permutevar8x32_ps(scales, _mm256_sub_epi32(ip, c))};
}

/// Native voxels of type T at eight offsets as windowed floats: x-neighbour pairs (as
/// valueRow8 gathers them).
template <class T>
struct NativeGather8 {
    [[gnu::always_inline]] __m256 window(__m256 x) const
    {
        return _mm256_sub_ps(_mm256_min_ps(_mm256_max_ps(x, wLo), wHi), wLo);
    }

    [[gnu::always_inline]] void pairs(const void* v, __m256i at, __m256& lo, __m256& hi) const
    {
        if constexpr (std::is_same_v<T, float>) {
            const double* pairsAt = static_cast<const double*>(v);
            const __m256 p0 = _mm256_castpd_ps(_mm256_i32gather_pd(pairsAt, _mm256_castsi256_si128(at), 4));
            const __m256 p1 = _mm256_castpd_ps(_mm256_i32gather_pd(pairsAt, _mm256_extracti128_si256(at, 1), 4));
            const __m256 even = _mm256_shuffle_ps(p0, p1, _MM_SHUFFLE(2, 0, 2, 0));
            const __m256 odd = _mm256_shuffle_ps(p0, p1, _MM_SHUFFLE(3, 1, 3, 1));
            lo = _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(even), _MM_SHUFFLE(3, 1, 2, 0)));
            hi = _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(odd), _MM_SHUFFLE(3, 1, 2, 0)));
        } else {
            const __m256i p = _mm256_i32gather_epi32(static_cast<const int*>(v), at, int(sizeof(T)));
            lo = _mm256_cvtepi32_ps(low(p));
            hi = _mm256_cvtepi32_ps(high(p));
        }
        lo = window(lo);
        hi = window(hi);
    }

    /// The lower and upper voxel of 32-bit elements of 16- or 8-bit voxels.
    static __m256i low(__m256i p)
    {
        if constexpr (std::is_same_v<T, int16_t>) return _mm256_srai_epi32(_mm256_slli_epi32(p, 16), 16);
        return _mm256_and_si256(p, _mm256_set1_epi32((1 << (8 * sizeof(T))) - 1));
    }
    static __m256i high(__m256i p)
    {
        if constexpr (std::is_same_v<T, int16_t>) return _mm256_srai_epi32(p, 16);
        if constexpr (std::is_same_v<T, uint16_t>) return _mm256_srli_epi32(p, 16);
        return _mm256_and_si256(_mm256_srli_epi32(p, 8), _mm256_set1_epi32(0xff));
    }

    __m256 wLo, wHi;
};

/// A corner row's four voxels along x, windowed: below x0 (m), x0 (v), x1 (w), above x1 (p).
struct RowX8 {
    __m256 m, v, w, p;
};

/// Reads the corner rows of eight samples along x as avx512::RowsX16 does: 8- and 16-bit
/// voxels as one element from m with each voxel shifted out by its lane's place, floats
/// as the pairs from m and up to p with the corners picked from them on the faces.
template <class T>
struct RowsX8 {
    [[gnu::always_inline]] RowsX8(const StencilAxis8& ax, const NativeGather8<T>& in) : mAx(ax), mIn(in)
    {
        const __m256i zero = _mm256_setzero_si256(), one = _mm256_set1_epi32(1);
        mLow = _mm256_castsi256_ps(_mm256_cmpeq_epi32(ax.m, zero));
        mHigh = _mm256_castsi256_ps(_mm256_cmpeq_epi32(ax.p, one));
        const __m256i v = _mm256_sub_epi32(zero, ax.m), w = _mm256_add_epi32(v, one), p = _mm256_sub_epi32(ax.p, ax.m);
        if constexpr (sizeof(T) == 2) {
            auto bits = [](__m256i place, int half) {
                const __m128i h = half ? _mm256_extracti128_si256(place, 1) : _mm256_castsi256_si128(place);
                return _mm256_slli_epi64(_mm256_cvtepu32_epi64(h), 4);
            };
            mShift[0][0] = bits(v, 0), mShift[0][1] = bits(v, 1);
            mShift[1][0] = bits(w, 0), mShift[1][1] = bits(w, 1);
            mShift[2][0] = bits(p, 0), mShift[2][1] = bits(p, 1);
        } else if constexpr (sizeof(T) == 1) {
            mShift[0][0] = _mm256_slli_epi32(v, 3);
            mShift[1][0] = _mm256_slli_epi32(w, 3);
            mShift[2][0] = _mm256_slli_epi32(p, 3);
        }
    }

    [[gnu::always_inline]] RowX8 operator()(const void* v, __m256i r) const
    {
        const __m256i from = _mm256_add_epi32(r, mAx.m);
        RowX8 x;
        if constexpr (std::is_same_v<T, float>) {
            __m256 a1, b0;
            mIn.pairs(v, from, x.m, a1);
            mIn.pairs(v, _mm256_sub_epi32(_mm256_add_epi32(r, mAx.p), _mm256_set1_epi32(1)), b0, x.p);
            x.v = _mm256_blendv_ps(a1, x.m, mLow);
            x.w = _mm256_blendv_ps(b0, x.p, mHigh);
            return x;
        } else if constexpr (sizeof(T) == 2) {
            const auto* q = static_cast<const long long*>(v);
            const __m256i q0 = _mm256_i32gather_epi64(q, _mm256_castsi256_si128(from), 2);
            const __m256i q1 = _mm256_i32gather_epi64(q, _mm256_extracti128_si256(from, 1), 2);
            // The low 32 bits of each 64-bit lane of both halves, in lane order.
            auto voxel = [](__m256i a, __m256i b) {
                const __m256 even = _mm256_shuffle_ps(_mm256_castsi256_ps(a), _mm256_castsi256_ps(b), _MM_SHUFFLE(2, 0, 2, 0));
                const __m256i e = _mm256_castpd_si256(_mm256_permute4x64_pd(_mm256_castps_pd(even), _MM_SHUFFLE(3, 1, 2, 0)));
                return NativeGather8<T>::low(e);
            };
            auto at = [&](int k) {
                return voxel(_mm256_srlv_epi64(q0, mShift[k][0]), _mm256_srlv_epi64(q1, mShift[k][1]));
            };
            x.m = window(voxel(q0, q1)), x.v = window(at(0)), x.w = window(at(1)), x.p = window(at(2));
            return x;
        } else {
            static_assert(std::is_same_v<T, uint8_t>);
            const __m256i q = _mm256_i32gather_epi32(static_cast<const int*>(v), from, 1);
            const __m256i mask = _mm256_set1_epi32(0xff);
            auto at = [&](int k) { return _mm256_and_si256(_mm256_srlv_epi32(q, mShift[k][0]), mask); };
            x.m = window(_mm256_and_si256(q, mask)), x.v = window(at(0)), x.w = window(at(1)), x.p = window(at(2));
            return x;
        }
    }

private:
    [[gnu::always_inline]] __m256 window(__m256i i) const { return mIn.window(_mm256_cvtepi32_ps(i)); }

    const StencilAxis8& mAx;
    const NativeGather8<T>& mIn;
    __m256 mLow, mHigh;
    __m256i mShift[3][2];  ///< bit shifts of v, w, p from m (per 64-bit half for 16-bit voxels)
};

/// Trilinear interpolation of q[x][y][z] in y, z, then x (avx512::Weights16).
struct Weights8 {
    __m256 fx, fy, fz, gx, gy, gz;

    [[gnu::always_inline]] __m256 operator()(__m256 q000, __m256 q010, __m256 q001, __m256 q011, __m256 q100,
                                             __m256 q110, __m256 q101, __m256 q111) const
    {
        const __m256 a0 = lerp(gy, q000, fy, q010), a1 = lerp(gy, q001, fy, q011);
        const __m256 b0 = lerp(gy, q100, fy, q110), b1 = lerp(gy, q101, fy, q111);
        const __m256 xa = lerp(gz, a0, fz, a1), xb = lerp(gz, b0, fz, b1);
        return lerp(gx, xa, fx, xb);
    }
};

/// s and ∇s/G of eight located samples into s[0..8), gx, gy, gz likewise.
template <class T>
[[gnu::always_inline]] inline void stencilRow8(const LaneGrid& g, const StencilGrid& st, const __m256 (&scales)[3],
                                               const Cells8& c, float* s, float* gx, float* gy, float* gz)
{
    const void* v = g.voxels;
    const NativeGather8<T> in{_mm256_set1_ps(g.lo), _mm256_set1_ps(g.hi)};
    const __m256 one = _mm256_set1_ps(1.0f);
    const StencilAxis8 ax = stencilAxis8(c.ix, st.last[0], 1, scales[0]);
    const StencilAxis8 ay = stencilAxis8(c.iy, st.last[1], st.stride[1], scales[1]);
    const StencilAxis8 az = stencilAxis8(c.iz, st.last[2], st.stride[2], scales[2]);
    const __m256i r00 = c.b, r10 = _mm256_add_epi32(c.b, _mm256_set1_epi32(g.strideY)),
                  r01 = _mm256_add_epi32(c.b, _mm256_set1_epi32(g.strideZ)),
                  r11 = _mm256_add_epi32(r10, _mm256_set1_epi32(g.strideZ));
    const RowsX8<T> rowsX(ax, in);
    const RowX8 x00 = rowsX(v, r00), x10 = rowsX(v, r10), x01 = rowsX(v, r01), x11 = rowsX(v, r11);
    const __m256 v00 = x00.v, w00 = x00.w, v10 = x10.v, w10 = x10.w, v01 = x01.v, w01 = x01.w, v11 = x11.v,
                 w11 = x11.w;  // corner rows yz: v at x0, w at x1
    const Weights8 wt{c.fx, c.fy, c.fz, _mm256_sub_ps(one, c.fx), _mm256_sub_ps(one, c.fy), _mm256_sub_ps(one, c.fz)};
    _mm256_storeu_ps(s, _mm256_div_ps(wt(v00, v10, v01, v11, w00, w10, w01, w11), _mm256_set1_ps(g.range)));

    auto d = [](__m256 up, __m256 below, __m256 k) { return _mm256_mul_ps(_mm256_sub_ps(up, below), k); };
    auto dx0 = [&](const RowX8& x) { return d(x.w, x.m, ax.k0); };
    auto dx1 = [&](const RowX8& x) { return d(x.p, x.v, ax.k1); };
    _mm256_storeu_ps(gx, wt(dx0(x00), dx0(x10), dx0(x01), dx0(x11), dx1(x00), dx1(x10), dx1(x01), dx1(x11)));

    __m256 mv0, mw0, mv1, mw1, pv0, pw0, pv1, pw1;  // m/p: below/above; v/w: x0/x1; z suffix
    in.pairs(v, _mm256_add_epi32(r00, ay.m), mv0, mw0);
    in.pairs(v, _mm256_add_epi32(r01, ay.m), mv1, mw1);
    in.pairs(v, _mm256_add_epi32(r00, ay.p), pv0, pw0);
    in.pairs(v, _mm256_add_epi32(r01, ay.p), pv1, pw1);
    _mm256_storeu_ps(gy, wt(d(v10, mv0, ay.k0), d(pv0, v00, ay.k1), d(v11, mv1, ay.k0), d(pv1, v01, ay.k1),
                            d(w10, mw0, ay.k0), d(pw0, w00, ay.k1), d(w11, mw1, ay.k0), d(pw1, w01, ay.k1)));

    // z: suffix y now.
    in.pairs(v, _mm256_add_epi32(r00, az.m), mv0, mw0);
    in.pairs(v, _mm256_add_epi32(r10, az.m), mv1, mw1);
    in.pairs(v, _mm256_add_epi32(r00, az.p), pv0, pw0);
    in.pairs(v, _mm256_add_epi32(r10, az.p), pv1, pw1);
    _mm256_storeu_ps(gz, wt(d(v01, mv0, az.k0), d(v11, mv1, az.k0), d(pv0, v00, az.k1), d(pv1, v10, az.k1),
                            d(w01, mw0, az.k0), d(w11, mw1, az.k0), d(pw0, w00, az.k1), d(pw1, w10, az.k1)));
}

/// s and ∇s/G at every lane's samples i < n, each into its [i·16 + r] block, for the 16
/// lanes lo (0–7) and hi (8–15), from native voxels of type T. Out of line, like the
/// other lane functions (dense_sampler_avx2.h).
template <class T>
[[gnu::noinline]] void stencilAcross16(const LaneGrid& g, const StencilGrid& st, const Lanes8& lo, const Lanes8& hi,
                                       int n, float* s, float* gx, float* gy, float* gz)
{
    __m256 scales[3];
    for (int a = 0; a < 3; ++a) scales[a] = _mm256_setr_ps(st.scale[a][0], st.scale[a][1], st.scale[a][2], 0, 0, 0, 0, 0);
    // The 12 voxel rows of the stencil of the pixel block's corner lanes, kPrefetchAhead
    // samples ahead (as the AVX-512 loop prefetches them), in the loop itself.
    const int64_t sy = int64_t(sizeof(T)) * g.strideY, sz = int64_t(sizeof(T)) * g.strideZ;
    const int64_t rows[12] = {0, sy, sz, sy + sz, -sz, sy - sz, 2 * sz, sy + 2 * sz, -sy, sz - sy, 2 * sy, 2 * sy + sz};
    for (int i = 0; i < n; ++i) {
        alignas(32) int32_t ahead[16];
        _mm256_store_si256(reinterpret_cast<__m256i*>(ahead), locate8(g, lo, i + kPrefetchAhead).b);
        _mm256_store_si256(reinterpret_cast<__m256i*>(ahead + 8), locate8(g, hi, i + kPrefetchAhead).b);
        for (int j : {0, 3, 12, 15}) {
            const char* p = static_cast<const char*>(g.voxels) + int64_t(sizeof(T)) * ahead[j];
            for (const int64_t row : rows) _mm_prefetch(p + row, _MM_HINT_T0);
        }
        const int k = i * 16;
        stencilRow8<T>(g, st, scales, locate8(g, lo, i), s + k, gx + k, gy + k, gz + k);
        stencilRow8<T>(g, st, scales, locate8(g, hi, i), s + k + 8, gx + k + 8, gy + k + 8, gz + k + 8);
    }
}

}  // namespace ibatm::avx2

#endif
