/// @file dense_sampler.h
/// @brief Trilinear sampling of a DenseField along a run of equally spaced positions.
///
/// The fast path samples whole ray segments at once: positions base + i·step for
/// i < n. Sampling values reads the native voxels (uint8, uint16, int16, float32;
/// DenseField::sampledVoxels) and normalises after the gather: each corner is clamped
/// to the window and shifted by its lo (windowed(), lane_grid.h), the eight are
/// interpolated, and the result is divided by hi − lo. Sampling values and gradients
/// reads the packed {s, ∇s/G} layout, where each corner is one 16-byte load and the
/// interpolation runs on 4-wide vectors.
///
/// Coordinates are box-local index coordinates, clamped to [0, n−1]. Along an axis with
/// one voxel the stride is 0, so 1×1×N volumes need no special case. Interpolation is
/// (1−f)·a + f·b, exact at both ends, so samples on voxel centres (the axis camera)
/// return the voxel values bit for bit. Both methods interpolate in the same order
/// (y, z, x) and renderer.cpp is compiled without FMA contraction; s from the packed
/// layout (normalised before interpolation) and from the native voxels (after) differ
/// by rounding only.
#pragma once

#include "core/dense_sampler_avx2.h"
#include "core/dense_sampler_avx512.h"
#include "core/dense_sampler_stencil.h"
#include "core/dense_sampler_stencil_avx2.h"
#include "core/dense_sampler_stencil_avx512.h"
#include "core/lane_grid.h"
#include "core/volume.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

namespace ibatm {

class DenseSampler {
public:
    explicit DenseSampler(const DenseField& field)
        : mVoxels(field.sampledVoxels())
        , mValueGradients(field.hasGradients() ? field.valueGradients().data() : nullptr)
    {
        const auto& d = field.geometry().dims;
        const int64_t stride[3] = {1, d[0], d[0] * d[1]};
        const auto& packed = field.packedStrides();
        for (int a = 0; a < 3; ++a) {
            mMax[a] = float(d[a] - 1);
            mCellMax[a] = d[a] > 1 ? int(d[a] - 2) : 0;
            mStride[a] = d[a] > 1 ? stride[a] : 0;
            mPackedStride[a] = d[a] > 1 ? packed[a] : 0;
        }
        // 32-bit voxel offsets (a corner and its neighbours stay below the voxel count), and
        // 32-bit packed record offsets with room for their ×4.
        const int64_t records = int64_t(field.valueGradients().size() / 4);
        mSmallIndex = d[0] * d[1] * d[2] < int64_t(std::numeric_limits<int32_t>::max()) &&
                      records < int64_t(std::numeric_limits<int32_t>::max()) / 4;
        mStencil = field.hasGradients() && field.gradientLayout() == GradientLayout::Stencil;
        mClamps = !windowHoldsEveryVoxel(field);
        const double g = field.gradientMax(), range = mVoxels.range;
        for (int a = 0; a < 3; ++a) {
            mStencilGrid.last[a] = int32_t(d[a] - 1);
            mStencilGrid.stride[a] = int32_t(stride[a]);
            // ∇s/G = Δ(windowed v) / ((i+ − i−)·h·range·G); 0 when G is (a constant field).
            const double unit = g > 0 ? 1.0 / (field.geometry().spacing[a] * range * g) : 0.0;
            mStencilGrid.scale[a][0] = 0.0f;
            mStencilGrid.scale[a][1] = float(unit);
            mStencilGrid.scale[a][2] = float(unit / 2);
        }
    }

    /// out[i] = s(base + i·step), i < n.
    void values(const float base[3], const float step[3], int n, float* out) const
    {
        // 32-bit offsets gather twice as many lanes per instruction as 64-bit ones.
        onType([&](auto t) {
            if (mSmallIndex)
                valuesImpl<decltype(t), int32_t>(base, step, n, out);
            else
                valuesImpl<decltype(t), int64_t>(base, step, n, out);
        });
    }

    /// s and the components of ∇s/G at base + i·step, i < n (needs computeGradients()).
    void valuesAndGradients(const float base[3], const float step[3], int n, float* s, float* gx, float* gy,
                            float* gz) const
    {
        if (mStencil) {
            onType([&](auto t) {
                const LaneGrid g = valueGrid();
                for (int i = 0; i < n; ++i) {
                    const float fi = float(i);
                    stencilSample<decltype(t)>(g, mStencilGrid, base[0] + fi * step[0], base[1] + fi * step[1],
                                               base[2] + fi * step[2], s[i], gx[i], gy[i], gz[i]);
                }
            });
            return;
        }
        // Pass 1, vectorised across samples: each sample's cell and fractions.
        alignas(64) int64_t cell[kMaxRun];
        alignas(64) float fx[kMaxRun], fy[kMaxRun], fz[kMaxRun];
        locateRun(base, step, n, cell, fx, fy, fz);
        interpolatePacked(n, cell, fx, fy, fz, s, gx, gy, gz);
    }

    /// The longest run sampled at once (a ray segment).
    static constexpr int kMaxRun = 64;

    /// Positions of a packet of rays: lane r's sample i sits at base_r + float(k_r + i)·d_r
    /// in float (RaySamples::floatPosition), so a sample's position depends only on its
    /// index on the ray (not on where a segment starts, nor on skipping).
    struct Lanes {
        static constexpr int kMax = 16;
        int count = 0;
        alignas(64) float bx[kMax], by[kMax], bz[kMax];
        alignas(64) float dx[kMax], dy[kMax], dz[kMax];
        alignas(64) int32_t k[kMax];  ///< the segment's first sample index
    };

    /// out[i·Lanes::kMax + r] = s at lane r's sample i, for i < n. Vectorised across the
    /// lanes: adjacent rays' samples are neighbours, so the gathers stay in L1. Lanes
    /// past l.count must hold copies of a valid lane (their outputs are ignored).
    void valuesAcross(const Lanes& l, int n, float* __restrict out) const
    {
#if defined(__AVX512F__)
        if (mStride[0] == 1) {
            onTypeAndClamp([&](auto t, auto clamp) {
                avx512::valuesAcross16<decltype(t), decltype(clamp)::value>(valueGrid(), lanes16(l), n, out);
            });
            return;
        }
#elif defined(__AVX2__)
        if (mStride[0] == 1) {
            valuesAcrossAvx2(l, n, out);
            return;
        }
#endif
        valuesAcrossPortable(l, n, out);
    }

#if defined(__AVX2__)
    /// The AVX2 lane loop (valuesAcross without AVX-512), callable on any AVX2 build so
    /// that it is tested where AVX-512 is present too. Needs an x stride of 1.
    void valuesAcrossAvx2(const Lanes& l, int n, float* __restrict out) const
    {
        onTypeAndClamp([&](auto t, auto clamp) {
            avx2::valuesAcross16<decltype(t), decltype(clamp)::value>(valueGrid(), avx2Half(l, 0), avx2Half(l, 1), n, out);
        });
    }
    /// The AVX2 gradient lane loop (valuesAndGradientsAcross without AVX-512, either
    /// layout), likewise callable on any AVX2 build. Needs an x stride of 1.
    void valuesAndGradientsAcrossAvx2(const Lanes& l, int n, float* __restrict s, float* __restrict gx,
                                      float* __restrict gy, float* __restrict gz) const
    {
        if (mStencil) {
            onType([&](auto t) {
                avx2::stencilAcross16<decltype(t)>(valueGrid(), mStencilGrid, avx2Half(l, 0), avx2Half(l, 1), n, s,
                                                   gx, gy, gz);
            });
            return;
        }
        avx2::valuesAndGradientsAcross16(packedGrid(), avx2Half(l, 0), avx2Half(l, 1), n, s, gx, gy, gz);
    }
    /// Whether valuesAcrossAvx2 applies (an x axis of more than one voxel).
    bool supportsAvx2Lanes() const { return mStride[0] == 1; }
#endif

    /// The lane loop in portable C++ (auto-vectorised): the reference for the SIMD path.
    void valuesAcrossPortable(const Lanes& l, int n, float* __restrict out) const
    {
        onTypeAndClamp([&](auto t, auto clamp) { valuesAcrossPortableImpl<decltype(t), decltype(clamp)::value>(l, n, out); });
    }

    /// Whether the lane loops clamp each corner to the window: false where every voxel
    /// already lies in it (windowHoldsEveryVoxel), so the clamp is the identity.
    bool clamps() const { return mClamps; }

    /// s and ∇s/G at every lane's samples i < n, in the same [i·kMax + r] layout.
    void valuesAndGradientsAcross(const Lanes& l, int n, float* __restrict s, float* __restrict gx,
                                  float* __restrict gy, float* __restrict gz) const
    {
#if defined(__AVX512F__)
        if (mStride[0] == 1 && mStencil) {
            onType([&](auto t) {
                avx512::stencilAcross16<decltype(t)>(valueGrid(), mStencilGrid, lanes16(l), n, s, gx, gy, gz);
            });
            return;
        }
        if (mStride[0] == 1) {
            avx512::valuesAndGradientsAcross16(packedGrid(), lanes16(l), n, s, gx, gy, gz);
            return;
        }
#elif defined(__AVX2__)
        if (mStride[0] == 1) {
            valuesAndGradientsAcrossAvx2(l, n, s, gx, gy, gz);
            return;
        }
#endif
        valuesAndGradientsAcrossPortable(l, n, s, gx, gy, gz);
    }

    /// The portable form: for each i, the cells of all lanes, then each lane's four
    /// 8-wide loads (interpolatePacked); or each lane's stencilSample.
    void valuesAndGradientsAcrossPortable(const Lanes& l, int n, float* __restrict s, float* __restrict gx,
                                          float* __restrict gy, float* __restrict gz) const
    {
        if (mStencil) {
            onType([&](auto t) { stencilAcross<decltype(t)>(l, n, s, gx, gy, gz); });
            return;
        }
        const int nr = l.count;
        alignas(64) int64_t cell[Lanes::kMax];
        alignas(64) float fx[Lanes::kMax], fy[Lanes::kMax], fz[Lanes::kMax];
        for (int i = 0; i < n; ++i) {
#pragma omp simd
            for (int r = 0; r < nr; ++r) {
                const Cell c = locate(l, r, i, mPackedStride);
                cell[r] = c.offset;
                fx[r] = c.fx, fy[r] = c.fy, fz[r] = c.fz;
            }
            const int k = i * Lanes::kMax;
            interpolatePacked(nr, cell, fx, fy, fz, s + k, gx + k, gy + k, gz + k);
        }
    }

    /// Whether valuesAcross may be used: it takes 32-bit voxel offsets.
    bool supportsLanes() const { return mSmallIndex; }


private:
    /// Calls f(T{}) with the sampled voxels' type T (uint8_t, uint16_t, int16_t or float).
    template <class F>
    [[gnu::always_inline]] void onType(F&& f) const
    {
        switch (mVoxels.type) {
        case VoxelType::UInt8: f(uint8_t{}); break;
        case VoxelType::UInt16: f(uint16_t{}); break;
        case VoxelType::Int16: f(int16_t{}); break;
        default: f(float{}); break;  // Float32 (a float64 grid is sampled as normalised float32)
        }
    }

    /// f(T{}, std::bool_constant<clamps()>{}): the value lane loops' instantiation.
    template <class F>
    [[gnu::always_inline]] void onTypeAndClamp(F&& f) const
    {
        onType([&](auto t) {
            if (mClamps)
                f(t, std::true_type{});
            else
                f(t, std::false_type{});
        });
    }

    /// Whether windowed(v) = v − lo for every voxel v the lane loops read, bit for bit:
    /// no NaN or ±Inf, the finite range inside [lo, hi], and no −0 that the clamp would
    /// turn into +0 (only possible for float voxels with lo = 0). The clamp, 2 of the 3
    /// instructions native sampling added to each of a sample's eight corners, had made
    /// dvr on the peers' view 8.6 % slower than sampling a normalised float copy.
    static bool windowHoldsEveryVoxel(const DenseField& field)
    {
        const SampledVoxels& v = field.sampledVoxels();
        const VolumeStats& st = field.stats();
        if (!field.holdsNativeVoxels()) return false;  // only the packed records are left
        if (v.data != static_cast<const void*>(field.raw().data.data())) return false;  // a converted copy
        const float lo = float(v.lo), hi = float(v.hi), dataMin = float(st.dataMin), dataMax = float(st.dataMax);
        if (st.nonFinite != 0 || !(dataMin >= lo) || !(dataMax <= hi)) return false;
        return v.type != VoxelType::Float32 || lo != 0.0f || dataMin > 0.0f;
    }

    /// The native voxels, or the packed records, as the lane loops read them.
    LaneGrid valueGrid() const { return laneGrid(mVoxels.data, mStride); }
    LaneGrid packedGrid() const { return laneGrid(mValueGradients, mPackedStride); }
    LaneGrid laneGrid(const void* voxels, const int64_t* stride) const
    {
        return {voxels,           {mMax[0], mMax[1], mMax[2]}, {mCellMax[0], mCellMax[1], mCellMax[2]},
                int32_t(stride[1]), int32_t(stride[2]),        mVoxels.lo,
                mVoxels.hi,       mVoxels.range};
    }

    /// The stencil layout's lane loop: each lane's sample located as locate() does, so that
    /// s has the value lanes' bits.
    template <class T>
    void stencilAcross(const Lanes& l, int n, float* __restrict s, float* __restrict gx, float* __restrict gy,
                       float* __restrict gz) const
    {
        const LaneGrid g = valueGrid();
        const int nr = l.count;
        for (int i = 0; i < n; ++i) {
            const int k = i * Lanes::kMax;
#pragma omp simd
            for (int r = 0; r < nr; ++r) {
                const float u = float(l.k[r] + i);
                stencilSample<T>(g, mStencilGrid, l.bx[r] + u * l.dx[r], l.by[r] + u * l.dy[r], l.bz[r] + u * l.dz[r],
                                 s[k + r], gx[k + r], gy[k + r], gz[k + r]);
            }
        }
    }

    template <class T, bool Clamp>
    void valuesAcrossPortableImpl(const Lanes& l, int n, float* __restrict out) const
    {
        const T* __restrict v = static_cast<const T*>(mVoxels.data);
        const float lo = mVoxels.lo, hi = mVoxels.hi, range = mVoxels.range;
        const int nr = l.count;
        const int32_t sx = int32_t(mStride[0]), sy = int32_t(mStride[1]), sz = int32_t(mStride[2]);
        for (int i = 0; i < n; ++i) {
            float* __restrict o = out + i * Lanes::kMax;
#pragma omp simd
            for (int r = 0; r < nr; ++r) {
                const Cell c = locate(l, r, i, mStride);
                const int32_t b = c.offset;
                auto w = [&](int32_t at) { return Clamp ? windowed(float(v[at]), lo, hi) : float(v[at]) - lo; };
                const float gx = 1.0f - c.fx, gy = 1.0f - c.fy, gz = 1.0f - c.fz;
                const float a0 = gy * w(b) + c.fy * w(b + sy);
                const float a1 = gy * w(b + sz) + c.fy * w(b + sz + sy);
                const float b0 = gy * w(b + sx) + c.fy * w(b + sx + sy);
                const float b1 = gy * w(b + sx + sz) + c.fy * w(b + sx + sz + sy);
                const float xa = gz * a0 + c.fz * a1;
                const float xb = gz * b0 + c.fz * b1;
                o[r] = (gx * xa + c.fx * xb) / range;
            }
        }
    }
#if defined(__AVX2__)
    /// Lanes 8h … 8h + 7 in registers.
    static avx2::Lanes8 avx2Half(const Lanes& l, int h)
    {
        const int o = 8 * h;
        return avx2::loadLanes8(l.bx + o, l.by + o, l.bz + o, l.dx + o, l.dy + o, l.dz + o, l.k + o);
    }
#endif
#if defined(__AVX512F__)
    static avx512::Lanes16 lanes16(const Lanes& l) { return avx512::loadLanes(l.bx, l.by, l.bz, l.dx, l.dy, l.dz, l.k); }
#endif

    /// A sample's cell: the linear index of its lower corner and its fractions.
    struct Cell {
        int32_t offset;
        float fx, fy, fz;
    };

    /// Lane r's sample i, clamped to the box (the one place the lane paths locate
    /// samples); `stride`: the values' or the packed records'.
    [[gnu::always_inline]] Cell locate(const Lanes& l, int r, int i, const int64_t* stride) const
    {
        const float u = float(l.k[r] + i);
        const float x = std::min(std::max(l.bx[r] + u * l.dx[r], 0.0f), mMax[0]);
        const float y = std::min(std::max(l.by[r] + u * l.dy[r], 0.0f), mMax[1]);
        const float z = std::min(std::max(l.bz[r] + u * l.dz[r], 0.0f), mMax[2]);
        const int ix = std::min(int(x), mCellMax[0]), iy = std::min(int(y), mCellMax[1]),
                  iz = std::min(int(z), mCellMax[2]);
        // Along a single-voxel x axis ix is 0; the x stride is folded in as 1 or 0.
        return {ix + iy * int32_t(stride[1]) + iz * int32_t(stride[2]), x - float(ix), y - float(iy),
                z - float(iz)};
    }

    /// For each j < n: {s, ∇s/G} at the packed cell[j] with fractions f[j]. The two
    /// x-neighbours {s, ∇s/G}{x, x+1} of a corner pair are 32 contiguous bytes, so four
    /// 8-wide loads fetch all eight corners; lerp in y and z on both neighbours at
    /// once, then in x between the halves (the order of the value-only paths).
    void interpolatePacked(int n, const int64_t* cell, const float* fx, const float* fy, const float* fz,
                           float* s, float* gx, float* gy, float* gz) const
    {
        using V8 = float __attribute__((vector_size(32)));
        using V4 = float __attribute__((vector_size(16)));
        auto load = [](const float* p) {
            V8 v;
            std::memcpy(&v, p, sizeof v);
            return v;
        };
        const int64_t sx = mPackedStride[0], sy = 4 * mPackedStride[1], sz = 4 * mPackedStride[2];
        for (int j = 0; j < n; ++j) {
            const float* p = mValueGradients + 4 * cell[j];
            const float wy = fy[j], wz = fz[j];
            const V8 y0 = (1.0f - wy) * load(p) + wy * load(p + sy);
            const V8 y1 = (1.0f - wy) * load(p + sz) + wy * load(p + sz + sy);
            const V8 yz = (1.0f - wz) * y0 + wz * y1;
            const V4 lo = {yz[0], yz[1], yz[2], yz[3]};
            // sx = 0 on a single-voxel x axis: the "x + 1" half is the same voxel.
            const V4 hi = sx ? V4{yz[4], yz[5], yz[6], yz[7]} : lo;
            const V4 r = (1.0f - fx[j]) * lo + fx[j] * hi;
            s[j] = r[0];
            gx[j] = r[1];
            gy[j] = r[2];
            gz[j] = r[3];
        }
    }

    /// Cell offsets (the lower corner's packed record) and fractions of a run.
    void locateRun(const float base[3], const float step[3], int n, int64_t* __restrict cell,
                   float* __restrict fx, float* __restrict fy, float* __restrict fz) const
    {
        const float bx = base[0], by = base[1], bz = base[2];
        const float dx = step[0], dy = step[1], dz = step[2];
        const float mx = mMax[0], my = mMax[1], mz = mMax[2];
        const int cx = mCellMax[0], cy = mCellMax[1], cz = mCellMax[2];
        const int64_t sy = mPackedStride[1], sz = mPackedStride[2];
#pragma omp simd
        for (int i = 0; i < n; ++i) {
            const float fi = float(i);
            const float x = std::min(std::max(bx + fi * dx, 0.0f), mx);
            const float y = std::min(std::max(by + fi * dy, 0.0f), my);
            const float z = std::min(std::max(bz + fi * dz, 0.0f), mz);
            const int ix = std::min(int(x), cx), iy = std::min(int(y), cy), iz = std::min(int(z), cz);
            fx[i] = x - float(ix);
            fy[i] = y - float(iy);
            fz[i] = z - float(iz);
            // Along a single-voxel x axis ix is 0; the x stride is folded in as 1 or 0.
            cell[i] = int64_t(ix) + int64_t(iy) * sy + int64_t(iz) * sz;
        }
    }

    template <class T, class Index>
    void valuesImpl(const float base[3], const float step[3], int n, float* __restrict out) const
    {
        const T* __restrict v = static_cast<const T*>(mVoxels.data);
        const float lo = mVoxels.lo, hi = mVoxels.hi, range = mVoxels.range;
        auto w = [&](Index at) { return windowed(float(v[at]), lo, hi); };
        const float bx = base[0], by = base[1], bz = base[2];
        const float dx = step[0], dy = step[1], dz = step[2];
        const float mx = mMax[0], my = mMax[1], mz = mMax[2];
        const int cx = mCellMax[0], cy = mCellMax[1], cz = mCellMax[2];
        const Index sx = Index(mStride[0]), sy = Index(mStride[1]), sz = Index(mStride[2]);
#pragma omp simd
        for (int i = 0; i < n; ++i) {
            const float fi = float(i);
            const float x = std::min(std::max(bx + fi * dx, 0.0f), mx);
            const float y = std::min(std::max(by + fi * dy, 0.0f), my);
            const float z = std::min(std::max(bz + fi * dz, 0.0f), mz);
            const int ix = std::min(int(x), cx), iy = std::min(int(y), cy), iz = std::min(int(z), cz);
            const float fx = x - float(ix), fy = y - float(iy), fz = z - float(iz);
            const float gx = 1.0f - fx, gy = 1.0f - fy, gz = 1.0f - fz;
            const Index b = Index(ix) * sx + Index(iy) * sy + Index(iz) * sz;
            // y, then z, then x: the order of valuesAndGradients() and the lane loops.
            const float a0 = gy * w(b) + fy * w(b + sy);
            const float a1 = gy * w(b + sz) + fy * w(b + sz + sy);
            const float b0 = gy * w(b + sx) + fy * w(b + sx + sy);
            const float b1 = gy * w(b + sx + sz) + fy * w(b + sx + sz + sy);
            const float xa = gz * a0 + fz * a1;
            const float xb = gz * b0 + fz * b1;
            out[i] = (gx * xa + fx * xb) / range;
        }
    }

    SampledVoxels mVoxels;
    const float* mValueGradients;
    float mMax[3];
    int mCellMax[3];
    int64_t mStride[3];
    int64_t mPackedStride[3];  // of the packed records (DenseField::packedStrides)
    bool mSmallIndex = true;
    bool mStencil = false;  // ∇s/G from the voxels' stencil (GradientLayout::Stencil)
    bool mClamps = true;    // the value lane loops clamp to the window (clamps())
    StencilGrid mStencilGrid;
};

}  // namespace ibatm
