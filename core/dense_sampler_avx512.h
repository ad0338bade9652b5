/// @file dense_sampler_avx512.h
/// @brief AVX-512 trilinear sampling of 16 lanes, two x-neighbours per gathered element.
///
/// The portable lane loop (DenseSampler::valuesAcrossPortable) compiles to eight
/// 16-wide gathers per sample row. Gathers cost by the element on this class of CPU,
/// so here each of the four corner pairs {v[b], v[b + 1]} is fetched as one 64-bit
/// element: eight 8-wide gathers instead (1.4× in a micro-benchmark). Both functions
/// prefetch the voxels a few samples ahead, which took the peers' view from 114 to
/// 73 ms on one core (results/bench/README.md). The arithmetic is the portable path's,
/// operation for operation (no FMA), so both give the same bits
/// (tests/unit/dense_sampler_test.cpp).
#pragma once

#if defined(__AVX512F__)

#include "core/lane_grid.h"

#include <immintrin.h>

#include <cstdint>
#include <initializer_list>
#include <type_traits>

namespace ibatm::avx512 {

/// The 16 lanes' positions (DenseSampler::Lanes), in registers.
struct Lanes16 {
    __m512 bx, by, bz, dx, dy, dz;
    __m512i k;
};

/// A row of 16 samples located: lower-corner voxel offsets, each axis' lower-corner index
/// (the stencil layout's neighbours start there; unused by the packed layout, so dead once
/// inlined) and fractions.
struct Cells16 {
    __m512i b, ix, iy, iz;
    __m512 fx, fy, fz;
};

/// Sample i of every lane, clamped to the box: the portable DenseSampler::locate.
[[gnu::always_inline]] inline Cells16 locate16(const LaneGrid& g, const Lanes16& l, int i)
{
    const __m512 u = _mm512_cvtepi32_ps(_mm512_add_epi32(l.k, _mm512_set1_epi32(i)));
    auto axis = [&](__m512 b, __m512 d, int a, __m512i& cell) {
        const __m512 p = _mm512_min_ps(_mm512_max_ps(_mm512_add_ps(b, _mm512_mul_ps(u, d)), _mm512_setzero_ps()),
                                       _mm512_set1_ps(g.max[a]));
        cell = _mm512_min_epi32(_mm512_cvttps_epi32(p), _mm512_set1_epi32(g.cellMax[a]));
        return _mm512_sub_ps(p, _mm512_cvtepi32_ps(cell));
    };
    Cells16 c;
    c.fx = axis(l.bx, l.dx, 0, c.ix);
    c.fy = axis(l.by, l.dy, 1, c.iy);
    c.fz = axis(l.bz, l.dz, 2, c.iz);
    c.b = _mm512_add_epi32(c.ix, _mm512_add_epi32(_mm512_mullo_epi32(c.iy, _mm512_set1_epi32(g.strideY)),
                                                  _mm512_mullo_epi32(c.iz, _mm512_set1_epi32(g.strideZ))));
    return c;
}

inline Lanes16 loadLanes(const float* bx, const float* by, const float* bz, const float* dx, const float* dy,
                         const float* dz, const int32_t* k)
{
    return {_mm512_loadu_ps(bx), _mm512_loadu_ps(by), _mm512_loadu_ps(bz), _mm512_loadu_ps(dx),
            _mm512_loadu_ps(dy), _mm512_loadu_ps(dz), _mm512_loadu_si512(k)};
}

/// Samples ahead on the rays whose voxels are prefetched: rays cross the volume
/// diagonally, which the hardware prefetchers do not follow (8 measured best).
inline constexpr int kPrefetchAhead = 8;

/// Each row of the lanes located once, kPrefetchAhead rows before it is sampled: the
/// prefetch of its voxels and its sampling share the location (a ring of rows), which
/// otherwise took two of the cell arithmetic per row.
class RowsAhead {
public:
    /// @param voxel  the byte size of one voxel's record at `base`
    RowsAhead(const LaneGrid& g, const Lanes16& l, int n, const void* base, int64_t voxel)
        : mG(g), mL(l), mBase(static_cast<const char*>(base)), mVoxel(voxel)
    {
        for (int i = 0; i < kPrefetchAhead && i < n; ++i) mRing[i] = locate16(g, l, i);
    }

    /// Row i located; prefetches the voxels of row i + kPrefetchAhead, located for then.
    /// Rows past the segment are prefetched too: the ray's next segment starts there.
    [[gnu::always_inline]] Cells16 take(int i)
    {
        Cells16& slot = mRing[i % kPrefetchAhead];
        const Cells16 c = slot;
        slot = locate16(mG, mL, i + kPrefetchAhead);
        prefetch(slot.b);
        return c;
    }

private:
    /// The four corner rows (y, z, y + 1, z + 1) of the packet's corner lanes. Always
    /// inline: GCC takes a function that only prefetches for one without effects, and
    /// drops its calls.
    [[gnu::always_inline]] void prefetch(__m512i cells) const
    {
        alignas(64) int32_t ahead[16];
        _mm512_store_si512(ahead, cells);
        const int64_t sy = mVoxel * mG.strideY, sz = mVoxel * mG.strideZ;
        for (int j : {0, 3, 12, 15}) {  // the corners of the 4 × 4 pixel block
            const char* p = mBase + mVoxel * int64_t(ahead[j]);
            _mm_prefetch(p, _MM_HINT_T0);
            _mm_prefetch(p + sy, _MM_HINT_T0);
            _mm_prefetch(p + sz, _MM_HINT_T0);
            _mm_prefetch(p + sy + sz, _MM_HINT_T0);
        }
    }

    const LaneGrid& mG;
    const Lanes16& mL;
    const char* mBase;
    int64_t mVoxel;
    Cells16 mRing[kPrefetchAhead];
};

/// wa·a + wb·c, multiplied and added separately (the portable path's rounding).
inline __m512 lerp(__m512 wa, __m512 a, __m512 wb, __m512 c)
{
    return _mm512_add_ps(_mm512_mul_ps(wa, a), _mm512_mul_ps(wb, c));
}

/// (1 − f)·lo + f·hi, where lo and hi take 128-bit quarters of a (low half) and d (high
/// half) as the shuffle immediates Lo and Hi select: the z and x steps of the gradient loop.
template <int Lo, int Hi>
inline __m512 lerpQuarters(__m512 a, __m512 d, __m512 f)
{
    return lerp(_mm512_sub_ps(_mm512_set1_ps(1.0f), f), _mm512_shuffle_f32x4(a, d, Lo), f,
                _mm512_shuffle_f32x4(a, d, Hi));
}

/// The 16 x-neighbour pairs {v[at], v[at + 1]}, each one 64-bit element of two 8-wide
/// gathers, split into the x-low and x-high values. Made once outside a row loop, so
/// that its permutations stay in registers. Shared by the sampler and by fields read
/// at sample positions (voxel_field_avx512.h).
struct PairGather {
    [[gnu::always_inline]] void operator()(const float* v, __m512i at, __m512& lo, __m512& hi) const
    {
        const __m512 p0 = _mm512_castpd_ps(_mm512_i32gather_pd(_mm512_castsi512_si256(at), v, 4));
        const __m512 p1 = _mm512_castpd_ps(_mm512_i32gather_pd(_mm512_extracti64x4_epi64(at, 1), v, 4));
        lo = _mm512_permutex2var_ps(p0, even, p1);
        hi = _mm512_permutex2var_ps(p0, odd, p1);
    }

    const __m512i even = _mm512_set_epi32(30, 28, 26, 24, 22, 20, 18, 16, 14, 12, 10, 8, 6, 4, 2, 0);
    const __m512i odd = _mm512_set_epi32(31, 29, 27, 25, 23, 21, 19, 17, 15, 13, 11, 9, 7, 5, 3, 1);
};

/// The 16 x-neighbour pairs {v[at], v[at + 1]} of native voxels of type T as floats,
/// clamped to the window and shifted by lo (windowed(), lane_grid.h). Floats are pairs of
/// PairGather; a pair of 16- or 8-bit voxels is one 32-bit element of a 16-wide gather
/// (8-bit ones read two bytes past the pair, which VoxelBytes::kSlack allows). Clamp:
/// false where every voxel lies in the window (DenseSampler::clamps), so that the clamp
/// is the identity and only the shift remains.
template <class T, bool Clamp = true>
struct NativePairs {
    [[gnu::always_inline]] void operator()(const void* v, __m512i at, __m512& lo, __m512& hi) const
    {
        if constexpr (std::is_same_v<T, float>) {
            floats(static_cast<const float*>(v), at, lo, hi);
        } else {
            const __m512i p = _mm512_i32gather_epi32(at, v, int(sizeof(T)));
            if constexpr (std::is_same_v<T, uint16_t>) {
                lo = _mm512_cvtepi32_ps(_mm512_and_si512(p, _mm512_set1_epi32(0xffff)));
                hi = _mm512_cvtepi32_ps(_mm512_srli_epi32(p, 16));
            } else if constexpr (std::is_same_v<T, int16_t>) {
                lo = _mm512_cvtepi32_ps(_mm512_srai_epi32(_mm512_slli_epi32(p, 16), 16));
                hi = _mm512_cvtepi32_ps(_mm512_srai_epi32(p, 16));
            } else {
                static_assert(std::is_same_v<T, uint8_t>);
                lo = _mm512_cvtepi32_ps(_mm512_and_si512(p, _mm512_set1_epi32(0xff)));
                hi = _mm512_cvtepi32_ps(_mm512_and_si512(_mm512_srli_epi32(p, 8), _mm512_set1_epi32(0xff)));
            }
        }
        lo = window(lo);
        hi = window(hi);
    }
    /// windowed(): max first, so that a NaN (either operand) gives lo.
    [[gnu::always_inline]] __m512 window(__m512 x) const
    {
        if constexpr (!Clamp) return _mm512_sub_ps(x, wLo);
        return _mm512_sub_ps(_mm512_min_ps(_mm512_max_ps(x, wLo), wHi), wLo);
    }

    __m512 wLo, wHi;
    PairGather floats;
};

// The lane functions stay out of line: inlined into the kernel's packet loop (which
// GCC did once that loop got smaller), the chest CT with two measures rendered 10 %
// slower with every sample taken (55 → 60 ms, interleaved runs).
/// out[i·16 + r] = s at lane r's sample i, i < n, from native voxels of type T (Clamp:
/// NativePairs).
template <class T, bool Clamp = true>
[[gnu::noinline]] void valuesAcross16(const LaneGrid& g, const Lanes16& l, int n, float* out)
{
    const __m512 one = _mm512_set1_ps(1.0f), range = _mm512_set1_ps(g.range);
    const __m512i sY = _mm512_set1_epi32(g.strideY), sZ = _mm512_set1_epi32(g.strideZ);
    const NativePairs<T, Clamp> pairs{_mm512_set1_ps(g.lo), _mm512_set1_ps(g.hi), {}};
    RowsAhead rows(g, l, n, g.voxels, sizeof(T));
    for (int i = 0; i < n; ++i) {
        const Cells16 c = rows.take(i);
        __m512 v00, w00, v10, w10, v01, w01, v11, w11;  // v: x-low, w: x-high; yz suffix
        pairs(g.voxels, c.b, v00, w00);
        pairs(g.voxels, _mm512_add_epi32(c.b, sY), v10, w10);
        pairs(g.voxels, _mm512_add_epi32(c.b, sZ), v01, w01);
        pairs(g.voxels, _mm512_add_epi32(c.b, _mm512_add_epi32(sZ, sY)), v11, w11);
        const __m512 gx = _mm512_sub_ps(one, c.fx), gy = _mm512_sub_ps(one, c.fy), gz = _mm512_sub_ps(one, c.fz);
        const __m512 a0 = lerp(gy, v00, c.fy, v10), a1 = lerp(gy, v01, c.fy, v11);
        const __m512 b0 = lerp(gy, w00, c.fy, w10), b1 = lerp(gy, w01, c.fy, w11);
        const __m512 xa = lerp(gz, a0, c.fz, a1), xb = lerp(gz, b0, c.fz, b1);
        _mm512_storeu_ps(out + i * 16, _mm512_div_ps(lerp(gx, xa, c.fx, xb), range));
    }
}

/// s and ∇s/G at every lane's samples i < n from the packed {s, ∇s/G} layout (g.voxels), each
/// into its [i·16 + r] block. Per lane, the four 32-byte corner pairs are loaded as two
/// 64-byte rows (z0 | z1) and interpolated in y; then two lanes share each z step and
/// four each x step, so every step runs on full 512-bit vectors (the order of
/// interpolatePacked, element for element).
[[gnu::noinline]] inline void valuesAndGradientsAcross16(const LaneGrid& g, const Lanes16& l, int n, float* s, float* gx, float* gy,
                                       float* gz)
{
    const float* packed = g.records();
    const __m512 one = _mm512_set1_ps(1.0f);
    const int64_t sy = 4 * int64_t(g.strideY), sz = 4 * int64_t(g.strideZ);
    alignas(64) int64_t at[16];  // lane j's lower-corner record, as an address
    const __m512i base = _mm512_set1_epi64(reinterpret_cast<int64_t>(packed));
    auto address = [&](__m256i cells) {
        return _mm512_add_epi64(base, _mm512_slli_epi64(_mm512_cvtepi32_epi64(cells), 4));
    };
    auto row = [](const float* p0, const float* p1) {
        return _mm512_castpd_ps(_mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_castps_pd(_mm256_loadu_ps(p0))),
                                                   _mm256_castps_pd(_mm256_loadu_ps(p1)), 1));
    };
    // Lane j's corner pairs interpolated in y: {z0 row | z1 row}, each {x0 record, x1 record}.
    auto alongY = [&](const Cells16& c, int j) {
        const float* p = reinterpret_cast<const float*>(at[j]);
        // Lane j's weight is broadcast from the registers (a permute), not from memory:
        // this path is bound by loads (157 → 151 ms on the peers' view, one core).
        const __m512 fy = _mm512_permutexvar_ps(_mm512_set1_epi32(j), c.fy);
        return lerp(_mm512_sub_ps(one, fy), row(p, p + sz), fy, row(p + sy, p + sz + sy));
    };
    // Lane j's weight f in lanes 8h … 8h + 7 for lanes j + h (pairs) or 4q … 4q + 3 for j + q (quads).
    const __m512i pairLanes = _mm512_set_epi32(1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0);
    const __m512i quadLanes = _mm512_set_epi32(3, 3, 3, 3, 2, 2, 2, 2, 1, 1, 1, 1, 0, 0, 0, 0);
    auto weights = [](__m512i lanes, int j, __m512 f) {
        return _mm512_permutexvar_ps(_mm512_add_epi32(lanes, _mm512_set1_epi32(j)), f);
    };
    // Lanes j, j + 1 interpolated in z: {x0, x1 of lane j | x0, x1 of lane j + 1}.
    auto alongZ = [&](const Cells16& c, int j) {
        return lerpQuarters<_MM_SHUFFLE(1, 0, 1, 0), _MM_SHUFFLE(3, 2, 3, 2)>(alongY(c, j), alongY(c, j + 1),
                                                                            weights(pairLanes, j, c.fz));
    };
    // Lanes j … j + 3 interpolated in x: lane j + q's {s, ∇s/G} in the q-th quarter.
    auto alongX = [&](const Cells16& c, int j) {
        return lerpQuarters<_MM_SHUFFLE(2, 0, 2, 0), _MM_SHUFFLE(3, 1, 3, 1)>(alongZ(c, j), alongZ(c, j + 2),
                                                                            weights(quadLanes, j, c.fx));
    };
    // Lane j's channel c sits at 4j + c; split the four quarters' records into channels.
    const __m512i lo = _mm512_set_epi32(29, 25, 21, 17, 13, 9, 5, 1, 28, 24, 20, 16, 12, 8, 4, 0);
    const __m512i hi = _mm512_set_epi32(31, 27, 23, 19, 15, 11, 7, 3, 30, 26, 22, 18, 14, 10, 6, 2);
    const __m512i first = _mm512_set_epi32(23, 22, 21, 20, 19, 18, 17, 16, 7, 6, 5, 4, 3, 2, 1, 0);
    const __m512i second = _mm512_set_epi32(31, 30, 29, 28, 27, 26, 25, 24, 15, 14, 13, 12, 11, 10, 9, 8);
    RowsAhead rows(g, l, n, packed, 4 * sizeof(float));
    for (int i = 0; i < n; ++i) {
        const Cells16 c = rows.take(i);
        _mm512_store_si512(at, address(_mm512_castsi512_si256(c.b)));
        _mm512_store_si512(at + 8, address(_mm512_extracti64x4_epi64(c.b, 1)));
        // Read back from memory: one load per lane instead of three extracts, which GCC
        // makes of the stores otherwise (472 → 418 instructions a row; MI + MG on the
        // peers' view 125 → 122 ms, one core).
        asm volatile("" : "+m"(at));
        const __m512 r0 = alongX(c, 0), r1 = alongX(c, 4), r2 = alongX(c, 8), r3 = alongX(c, 12);
        // {s | gx} and {gy | gz} of lanes 0–7, then of lanes 8–15.
        const __m512 sg0 = _mm512_permutex2var_ps(r0, lo, r1), yz0 = _mm512_permutex2var_ps(r0, hi, r1);
        const __m512 sg1 = _mm512_permutex2var_ps(r2, lo, r3), yz1 = _mm512_permutex2var_ps(r2, hi, r3);
        const int k = i * 16;
        _mm512_storeu_ps(s + k, _mm512_permutex2var_ps(sg0, first, sg1));
        _mm512_storeu_ps(gx + k, _mm512_permutex2var_ps(sg0, second, sg1));
        _mm512_storeu_ps(gy + k, _mm512_permutex2var_ps(yz0, first, yz1));
        _mm512_storeu_ps(gz + k, _mm512_permutex2var_ps(yz0, second, yz1));
    }
}

}  // namespace ibatm::avx512

#endif
