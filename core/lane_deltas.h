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

/// out[b] = `field` read trilinearly at every cell's position (VoxelField::sample, the
/// same bits), with 32-bit voxel offsets where they fit: 16-wide gathers instead of 8
/// (local_variance on the peers' view, one thread, 275 → 220 ms).
inline void laneFieldValues(const VoxelField& field, const LaneSegments& seg, float* out)
{
    if (field.values.size() < size_t(std::numeric_limits<int32_t>::max()))
        lanePositionValues(seg, out, [&](float x, float y, float z) { return field.sample<float, int32_t>(x, y, z); });
    else
        lanePositionValues(seg, out, [&](float x, float y, float z) { return field.sample<float>(x, y, z); });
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
