/// @file lane_deltas.h
/// @brief The built-in measures' δ for a packet of segments in lock-step (LaneSegments).
///
/// Each lane carries its own state, so the loops run across the 16 lanes with no
/// carried dependency between them; every δ is computed with the same operations as
/// the measure's per-sample `step`, hence the same bits (tests/unit/measures_test.cpp,
/// LanePathMatchesSegmentPathBitForBit).
#pragma once

#include "core/measure.h"
#include "core/select_bits.h"
#include "core/voxel_field.h"
#include "core/voxel_field_avx512.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace ibatm {

/// Each lane's rows and the row where its ray starts, padded to kLanes so the loops run
/// over every lane: start[l] = 0 when the segment starts the ray, else −1 (no row). In
/// 32 bits, like count, so the loops compare lanes without 64-bit vectors.
struct LaneRows {
    static constexpr int kLanes = LaneSegments::kLanes;
    alignas(64) int32_t count[kLanes] = {};
    alignas(64) int32_t start[kLanes];
    explicit LaneRows(const LaneSegments& seg)
    {
        for (int l = 0; l < kLanes; ++l) start[l] = -1;
        for (int l = 0; l < seg.lanes; ++l) count[l] = seg.count[l], start[l] = seg.first[l] == 0 ? 0 : -1;
    }
};

/// One row of a lane's running maximum, where the row belongs to its segment: δ =
/// max(0, x − the maximum before), 0 where the ray starts (`starts` all ones), and the
/// maximum after. The max measures and mida's lane loop share it.
struct MaxStep {
    float delta, runMax;
};
inline MaxStep runningMaxStep(float x, float runMax, int32_t starts)
{
    const float d = x - runMax;
    const float raised = x > runMax ? x : runMax;
    return {selectBits(starts, 0.0f, d > 0.0f ? d : 0.0f), selectBits(starts, x, raised)};
}

/// Running-maximum measures: δ = max(0, v − max before), v from `block` (s or g).
inline void laneMaxDeltas(const float* block, const LaneSegments& seg, float w, MeasureState* const* st, float* sum)
{
    constexpr int kLanes = LaneSegments::kLanes;
    const LaneRows rows(seg);
    const int32_t* count = rows.count;
    const int32_t* start = rows.start;
    alignas(64) float runMax[kLanes] = {};
    for (int l = 0; l < seg.lanes; ++l) runMax[l] = st[l]->v[0];
    for (int i = 0; i < seg.span; ++i) {
        const float* x = block + i * kLanes;
        float* out = sum + i * kLanes;
#pragma omp simd
        for (int l = 0; l < kLanes; ++l) {
            const int32_t on = laneMask(i < count[l]);
            const MaxStep step = runningMaxStep(x[l], runMax[l], laneMask(i == start[l]));
            out[l] += selectBits(on, w * step.delta, 0.0f);
            runMax[l] = selectBits(on, step.runMax, runMax[l]);
        }
    }
    for (int l = 0; l < seg.lanes; ++l) st[l]->v[0] = runMax[l];
}

/// Previous-sample measures: δ = delta(v, previous v), v from `block` (s or g).
template <class Delta>
inline void lanePreviousDeltas(const float* block, const LaneSegments& seg, float w, MeasureState* const* st,
                               float* sum, Delta delta)
{
    constexpr int kLanes = LaneSegments::kLanes;
    const LaneRows rows(seg);
    const int32_t* count = rows.count;
    const int32_t* start = rows.start;
    alignas(64) float previous[kLanes] = {};
    for (int l = 0; l < seg.lanes; ++l) previous[l] = st[l]->v[0];
    for (int i = 0; i < seg.span; ++i) {
        const float* x = block + i * kLanes;
        float* out = sum + i * kLanes;
#pragma omp simd
        for (int l = 0; l < kLanes; ++l) {
            const int32_t on = laneMask(i < count[l]), starts = laneMask(i == start[l]);
            out[l] += selectBits(on & ~starts, w * delta(x[l], previous[l]), 0.0f);  // δ = 0 at the start
            previous[l] = selectBits(on, x[l], previous[l]);
        }
    }
    for (int l = 0; l < seg.lanes; ++l) st[l]->v[0] = previous[l];
}

/// out[b] = f(x, y, z) at every cell of the block's span rows (position-reading
/// measures: the quantity whose running max or change they take).
template <class F>
inline void lanePositionValues(const LaneSegments& seg, float* __restrict out, F f)
{
    const float* __restrict x = seg.x;
    const float* __restrict y = seg.y;
    const float* __restrict z = seg.z;
    const int cells = seg.span * LaneSegments::kLanes;
#pragma omp simd
    for (int b = 0; b < cells; ++b) out[b] = f(x[b], y[b], z[b]);
}

/// Prefetches the four voxel rows of the cell around (x, y, z) that VoxelField::sample
/// reads (a prefetch never faults, so the far faces need no care). Always inlined: GCC
/// deduces that a function which only prefetches has no effect and drops calls to it.
[[gnu::always_inline]] inline void prefetchCell(const VoxelField& field, float x, float y, float z)
{
    const auto& d = field.dims;
    const int64_t i = std::min<int64_t>(int64_t(std::clamp(x, 0.0f, float(d[0] - 1))), d[0] - 1);
    const int64_t j = std::min<int64_t>(int64_t(std::clamp(y, 0.0f, float(d[1] - 1))), std::max<int64_t>(0, d[1] - 2));
    const int64_t k = std::min<int64_t>(int64_t(std::clamp(z, 0.0f, float(d[2] - 1))), std::max<int64_t>(0, d[2] - 2));
    const float* b = field.values.data() + field.offset(i, j, k);
    const int64_t sy = d[0], sz = d[0] * d[1];
    __builtin_prefetch(b);
    __builtin_prefetch(b + sy);
    __builtin_prefetch(b + sz);
    __builtin_prefetch(b + sy + sz);
}

/// out[b] = `field` read trilinearly at every cell's position (VoxelField::sample, the
/// same bits), row by row: 32-bit voxel offsets where they fit (16-wide gathers instead
/// of 8), with AVX-512 one 64-bit element per x-neighbour pair (voxel_field_avx512.h),
/// and the corner lanes' voxels prefetched a few rows ahead. local_variance on the
/// peers' view, one thread: 275 → 220 ms with 32-bit offsets, → 157–168 with the pairs
/// and the prefetch (AVX2 build: 269 → 230 with the prefetch).
inline void laneFieldValues(const VoxelField& field, const LaneSegments& seg, float* __restrict out)
{
    constexpr int kLanes = LaneSegments::kLanes;
    constexpr int kAhead = 8;  // rows prefetched ahead, as the samplers do
    const bool small = field.values.size() < size_t(std::numeric_limits<int32_t>::max());
    const float* __restrict x = seg.x;
    const float* __restrict y = seg.y;
    const float* __restrict z = seg.z;
    for (int i = 0; i < seg.span; ++i) {
        const int row = i * kLanes;
        if (i + kAhead < seg.span)
            for (const int l : {0, 3, 12, 15}) {  // the corners of the 4 × 4 pixel block
                const int a = row + kAhead * kLanes + l;
                prefetchCell(field, x[a], y[a], z[a]);
            }
#if defined(__AVX512F__)
        if (small && field.dims[0] >= 2) {
            avx512::fieldValues16(field, x + row, y + row, z + row, out + row);
            continue;
        }
#endif
        if (small) {
#pragma omp simd
            for (int b = row; b < row + kLanes; ++b) out[b] = field.sample<float, int32_t>(x[b], y[b], z[b]);
        } else {
#pragma omp simd
            for (int b = row; b < row + kLanes; ++b) out[b] = field.sample<float>(x[b], y[b], z[b]);
        }
    }
}

/// Measures whose δ is a per-ray constant after the first sample (depth: Δ/L).
inline void laneConstantDeltas(const float* perLane, const LaneSegments& seg, float w, float* sum)
{
    constexpr int kLanes = LaneSegments::kLanes;
    const LaneRows rows(seg);
    const int32_t* count = rows.count;
    const int32_t* start = rows.start;
    alignas(64) float value[kLanes] = {};
    for (int l = 0; l < seg.lanes; ++l) value[l] = perLane[l];
    for (int i = 0; i < seg.span; ++i) {
        float* out = sum + i * kLanes;
#pragma omp simd
        for (int l = 0; l < kLanes; ++l) {
            const int32_t on = laneMask(i < count[l]) & ~laneMask(i == start[l]);
            out[l] += selectBits(on, w * value[l], 0.0f);
        }
    }
}

}  // namespace ibatm
