/// @file depth.h
/// @brief `depth`: step in depth, Δ/L per sample (eq. 9)
///
/// δ_i = d_i − d_{i−1} = Δ/L: every sample lowers α_dst a little, so deep structures show. Wan & Hansen 2010 eq. 9. Its δ is small (1/443 for 256³ at a 1-voxel step): useful weights are tens to hundreds.
///
/// @code{.yaml}
/// compositing:
///   mode: ibatm
///   weights: {depth: 50}
/// @endcode
#pragma once

#include "core/lane_deltas.h"
#include "core/measure.h"

namespace ibatm {

struct Depth : SampleMeasure<Depth> {
    static MeasureInfo describe()
    {
        return {"depth", "step in depth, Δ/L per sample (eq. 9)", 0, "none: δ is the constant Δ/L", ""};
    }
    template <class Real>
    static void first(const SegmentT<Real>&, MeasureStateT<Real>&)
    {
    }
    template <class Real>
    static Real step(const SegmentT<Real>& seg, int, MeasureStateT<Real>&)
    {
        // d_i − d_{i−1} is Δ/L exactly; reading it from the segment avoids the
        // cancellation of subtracting two nearly equal depths in float.
        return seg.stepOverL;
    }
    /// The float path for a packet of segments in lock-step.
    static void accumulateLaneBlock(const LaneSegments& seg, float w, MeasureState* const*, float* sum)
    {
        laneConstantDeltas(seg.stepOverL, seg, w, sum);
    }
    /// δ is Δ/L > 0 at every sample: a span can be skipped only where β cannot matter.
    static bool skipSpan(const SkipSpan& span, MeasureState&) { return span.alphaZero; }
};

}  // namespace ibatm
