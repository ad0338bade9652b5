/// @file dense_sampler_stencil_avx512.h
/// @brief AVX-512 stencil gradients (GradientLayout::Stencil) of 16 lanes: s and ∇s/G from
/// the native voxels by gathers, the operations of stencilSample (dense_sampler_stencil.h)
/// lane for lane, so both give the same bits.
///
/// Of a sample's 32 voxels, the eight corners and the 16 outer neighbours along y and z
/// are x-neighbour pairs (one 32-bit element of 16- and 8-bit voxels, one 64-bit element
/// of floats: NativePairs); the eight along x are single voxels. That is 12 pair gathers
/// and 8 single ones for a row of 16 samples. The faces' clamped neighbours are offsets
/// like any other, so there is no special case: a neighbour clamped onto its corner
/// reads that corner, and the difference's scale is the one for its span.
#pragma once

#if defined(__AVX512F__)

#include "core/dense_sampler_avx512.h"
#include "core/dense_sampler_stencil.h"
#include "core/lane_grid.h"

#include <immintrin.h>

#include <cstdint>
#include <type_traits>

namespace ibatm::avx512 {

/// A row of 16 samples located as locate16 locates it (the same operations, so the same
/// fractions and corner), with each axis' lower-corner index kept for the stencil.
struct StencilCells16 {
    __m512i b, ix, iy, iz;
    __m512 fx, fy, fz;
};

[[gnu::always_inline]] inline StencilCells16 locateStencil16(const LaneGrid& g, const Lanes16& l, int i)
{
    const __m512 u = _mm512_cvtepi32_ps(_mm512_add_epi32(l.k, _mm512_set1_epi32(i)));
    auto axis = [&](__m512 b, __m512 d, int a, __m512i& cell) {
        const __m512 p = _mm512_min_ps(_mm512_max_ps(_mm512_add_ps(b, _mm512_mul_ps(u, d)), _mm512_setzero_ps()),
                                       _mm512_set1_ps(g.max[a]));
        cell = _mm512_min_epi32(_mm512_cvttps_epi32(p), _mm512_set1_epi32(g.cellMax[a]));
        return _mm512_sub_ps(p, _mm512_cvtepi32_ps(cell));
    };
    StencilCells16 c;
    c.fx = axis(l.bx, l.dx, 0, c.ix);
    c.fy = axis(l.by, l.dy, 1, c.iy);
    c.fz = axis(l.bz, l.dz, 2, c.iz);
    c.b = _mm512_add_epi32(c.ix, _mm512_add_epi32(_mm512_mullo_epi32(c.iy, _mm512_set1_epi32(g.strideY)),
                                                  _mm512_mullo_epi32(c.iz, _mm512_set1_epi32(g.strideZ))));
    return c;
}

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

/// Single native voxels of type T at 16 offsets as windowed floats. 16- and 8-bit voxels
/// are read as 32-bit elements: `High` takes the voxel in the element's upper part, read
/// from the offset before it, so that no read passes the voxel that a pair would read.
template <class T>
struct NativeSingles {
    template <bool High>
    [[gnu::always_inline]] __m512 at(const void* v, __m512i i) const
    {
        __m512 x;
        if constexpr (std::is_same_v<T, float>) {
            x = _mm512_i32gather_ps(i, v, 4);
        } else {
            const __m512i e = High ? _mm512_sub_epi32(i, _mm512_set1_epi32(1)) : i;
            const __m512i p = _mm512_i32gather_epi32(e, v, int(sizeof(T)));
            constexpr int bits = 8 * sizeof(T);
            __m512i w;
            if constexpr (std::is_same_v<T, int16_t>)
                w = High ? _mm512_srai_epi32(p, 16) : _mm512_srai_epi32(_mm512_slli_epi32(p, 16), 16);
            else
                w = _mm512_and_si512(High ? _mm512_srli_epi32(p, bits) : p, _mm512_set1_epi32((1 << bits) - 1));
            x = _mm512_cvtepi32_ps(w);
        }
        return _mm512_sub_ps(_mm512_min_ps(_mm512_max_ps(x, wLo), wHi), wLo);
    }

    __m512 wLo, wHi;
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
    const NativeSingles<T> single{_mm512_set1_ps(g.lo), _mm512_set1_ps(g.hi)};
    __m512 scales[3];
    for (int a = 0; a < 3; ++a) scales[a] = _mm512_maskz_loadu_ps(0x7, st.scale[a]);
    // Each row is located kPrefetchAhead rows before it is sampled, and its corner rows
    // prefetched then (RowsAhead's ring, with the per-axis indices the stencil needs).
    StencilCells16 ring[kPrefetchAhead];
    auto prefetch = [&](__m512i cells) {
        alignas(64) int32_t ahead[16];
        _mm512_store_si512(ahead, cells);
        const int64_t sy = int64_t(sizeof(T)) * g.strideY, sz = int64_t(sizeof(T)) * g.strideZ;
        for (int j : {0, 3, 12, 15}) {  // the corners of the 4 × 4 pixel block
            const char* p = static_cast<const char*>(v) + int64_t(sizeof(T)) * ahead[j];
            _mm_prefetch(p, _MM_HINT_T0);
            _mm_prefetch(p + sy, _MM_HINT_T0);
            _mm_prefetch(p + sz, _MM_HINT_T0);
            _mm_prefetch(p + sy + sz, _MM_HINT_T0);
        }
    };
    for (int i = 0; i < kPrefetchAhead && i < n; ++i) ring[i] = locateStencil16(g, l, i);
    for (int i = 0; i < n; ++i) {
        StencilCells16& slot = ring[i % kPrefetchAhead];
        const StencilCells16 c = slot;
        slot = locateStencil16(g, l, i + kPrefetchAhead);
        prefetch(slot.b);

        const StencilAxis16 ax = stencilAxis16(c.ix, st.last[0], 1, scales[0]);
        const StencilAxis16 ay = stencilAxis16(c.iy, st.last[1], st.stride[1], scales[1]);
        const StencilAxis16 az = stencilAxis16(c.iz, st.last[2], st.stride[2], scales[2]);
        // The corner rows (suffix yz) as x pairs: v at x0, w at x1.
        const __m512i r00 = c.b, r10 = _mm512_add_epi32(c.b, sY), r01 = _mm512_add_epi32(c.b, sZ),
                      r11 = _mm512_add_epi32(r10, sZ);
        __m512 v00, w00, v10, w10, v01, w01, v11, w11;
        pairs(v, r00, v00, w00);
        pairs(v, r10, v10, w10);
        pairs(v, r01, v01, w01);
        pairs(v, r11, v11, w11);
        const Weights16 wt{c.fx, c.fy, c.fz, _mm512_sub_ps(one, c.fx), _mm512_sub_ps(one, c.fy),
                           _mm512_sub_ps(one, c.fz)};
        const int k = i * 16;
        _mm512_storeu_ps(s + k, _mm512_div_ps(wt(v00, v10, v01, v11, w00, w10, w01, w11), range));

        // x: each corner row's voxel below x0 and above x1.
        auto dx0 = [&](__m512i r, __m512 w) {
            return _mm512_mul_ps(_mm512_sub_ps(w, single.template at<false>(v, _mm512_add_epi32(r, ax.m))), ax.k0);
        };
        auto dx1 = [&](__m512i r, __m512 lowCorner) {
            return _mm512_mul_ps(_mm512_sub_ps(single.template at<true>(v, _mm512_add_epi32(r, ax.p)), lowCorner),
                                 ax.k1);
        };
        _mm512_storeu_ps(gx + k, wt(dx0(r00, w00), dx0(r10, w10), dx0(r01, w01), dx0(r11, w11), dx1(r00, v00),
                                    dx1(r10, v10), dx1(r01, v01), dx1(r11, v11)));

        // y: the pairs below y0 and above y1, at z0 and z1.
        __m512 mv0, mw0, mv1, mw1, pv0, pw0, pv1, pw1;  // m/p: below/above; v/w: x0/x1; z suffix
        pairs(v, _mm512_add_epi32(r00, ay.m), mv0, mw0);
        pairs(v, _mm512_add_epi32(r01, ay.m), mv1, mw1);
        pairs(v, _mm512_add_epi32(r00, ay.p), pv0, pw0);
        pairs(v, _mm512_add_epi32(r01, ay.p), pv1, pw1);
        auto d0 = [](__m512 up, __m512 below, __m512 k0) { return _mm512_mul_ps(_mm512_sub_ps(up, below), k0); };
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
