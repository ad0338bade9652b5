/// @file dense_sampler_stencil_avx2.h
/// @brief AVX2 stencil gradients (GradientLayout::Stencil) of 16 lanes in two halves of 8:
/// the gathers and operations of the AVX-512 path (dense_sampler_stencil_avx512.h), so the
/// same bits as stencilSample (dense_sampler_stencil.h), for CPUs without AVX-512.
#pragma once

#if defined(__AVX2__)

#include "core/dense_sampler_avx2.h"
#include "core/dense_sampler_stencil.h"
#include "core/lane_grid.h"

#include <immintrin.h>

#include <cstdint>
#include <type_traits>

namespace ibatm::avx2 {

/// Eight samples located as locate8 locates them, with each axis' lower-corner index.
struct StencilCells8 {
    __m256i b, ix, iy, iz;
    __m256 fx, fy, fz;
};

[[gnu::always_inline]] inline StencilCells8 locateStencil8(const LaneGrid& g, const Lanes8& l, int i)
{
    const __m256 u = _mm256_cvtepi32_ps(_mm256_add_epi32(l.k, _mm256_set1_epi32(i)));
    auto axis = [&](__m256 b, __m256 d, int a, __m256i& cell) {
        const __m256 p = _mm256_min_ps(_mm256_max_ps(_mm256_add_ps(b, _mm256_mul_ps(u, d)), _mm256_setzero_ps()),
                                       _mm256_set1_ps(g.max[a]));
        cell = _mm256_min_epi32(_mm256_cvttps_epi32(p), _mm256_set1_epi32(g.cellMax[a]));
        return _mm256_sub_ps(p, _mm256_cvtepi32_ps(cell));
    };
    StencilCells8 c;
    c.fx = axis(l.bx, l.dx, 0, c.ix);
    c.fy = axis(l.by, l.dy, 1, c.iy);
    c.fz = axis(l.bz, l.dz, 2, c.iz);
    c.b = _mm256_add_epi32(c.ix, _mm256_add_epi32(_mm256_mullo_epi32(c.iy, _mm256_set1_epi32(g.strideY)),
                                                  _mm256_mullo_epi32(c.iz, _mm256_set1_epi32(g.strideZ))));
    return c;
}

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
/// valueRow8 gathers them) and single voxels (as avx512::NativeSingles reads them).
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

    /// `High`: the voxel sits in the upper part of a 32-bit element read from the offset
    /// before it, so that no read passes the voxel.
    template <bool High>
    [[gnu::always_inline]] __m256 single(const void* v, __m256i i) const
    {
        if constexpr (std::is_same_v<T, float>) {
            return window(_mm256_i32gather_ps(static_cast<const float*>(v), i, 4));
        } else {
            const __m256i e = High ? _mm256_sub_epi32(i, _mm256_set1_epi32(1)) : i;
            const __m256i p = _mm256_i32gather_epi32(static_cast<const int*>(v), e, int(sizeof(T)));
            return window(_mm256_cvtepi32_ps(High ? high(p) : low(p)));
        }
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
                                               const StencilCells8& c, float* s, float* gx, float* gy, float* gz)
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
    __m256 v00, w00, v10, w10, v01, w01, v11, w11;  // corner rows yz: v at x0, w at x1
    in.pairs(v, r00, v00, w00);
    in.pairs(v, r10, v10, w10);
    in.pairs(v, r01, v01, w01);
    in.pairs(v, r11, v11, w11);
    const Weights8 wt{c.fx, c.fy, c.fz, _mm256_sub_ps(one, c.fx), _mm256_sub_ps(one, c.fy), _mm256_sub_ps(one, c.fz)};
    _mm256_storeu_ps(s, _mm256_div_ps(wt(v00, v10, v01, v11, w00, w10, w01, w11), _mm256_set1_ps(g.range)));

    auto d = [](__m256 up, __m256 below, __m256 k) { return _mm256_mul_ps(_mm256_sub_ps(up, below), k); };
    auto dx0 = [&](__m256i r, __m256 w) { return d(w, in.template single<false>(v, _mm256_add_epi32(r, ax.m)), ax.k0); };
    auto dx1 = [&](__m256i r, __m256 lowCorner) {
        return d(in.template single<true>(v, _mm256_add_epi32(r, ax.p)), lowCorner, ax.k1);
    };
    _mm256_storeu_ps(gx, wt(dx0(r00, w00), dx0(r10, w10), dx0(r01, w01), dx0(r11, w11), dx1(r00, v00), dx1(r10, v10),
                            dx1(r01, v01), dx1(r11, v11)));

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
    for (int i = 0; i < n; ++i) {
        prefetchCorners(g, lo, i, 0, g.voxels, sizeof(T));
        prefetchCorners(g, hi, i, 4, g.voxels, sizeof(T));
        const int k = i * 16;
        stencilRow8<T>(g, st, scales, locateStencil8(g, lo, i), s + k, gx + k, gy + k, gz + k);
        stencilRow8<T>(g, st, scales, locateStencil8(g, hi, i), s + k + 8, gx + k + 8, gy + k + 8, gz + k + 8);
    }
}

}  // namespace ibatm::avx2

#endif
