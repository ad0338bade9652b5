/// @file max_gradient.h
/// @brief `max_gradient`: rise of g above its running maximum (eq. 5)
///
/// δ_i = max(0, g_i − max_{j<i} g_j), g the normalised gradient magnitude. Wan & Hansen 2010 eq. 5.
///
/// @code{.yaml}
/// compositing:
///   mode: ibatm
///   weights: {max_gradient: 1.0}
/// @endcode
#pragma once

#include "core/measure.h"
#include "core/lane_deltas.h"
#include "core/prefix_max.h"

#include <algorithm>
#include <cmath>

namespace ibatm {

struct MaxGradient : SampleMeasure<MaxGradient> {
    static MeasureInfo describe()
    {
        return {"max_gradient", "rise of g above its running maximum (eq. 5)", kNeedGradient, "running max of g", ""};
    }
    template <class Real>
    static void first(const SegmentT<Real>& seg, MeasureStateT<Real>& st)
    {
        st.v[0] = seg.g[0];
    }
    template <class Real>
    static Real step(const SegmentT<Real>& seg, int i, MeasureStateT<Real>& st)
    {
        const Real delta = std::max(Real(0), seg.g[i] - st.v[0]);
        st.v[0] = std::max(st.v[0], seg.g[i]);
        return delta;
    }
    /// The float path for a whole segment: the same δ, 16 samples at a time.
    static void accumulateRun(const Segment& seg, float w, MeasureState& st, float* sum)
    {
        prefixMaxDeltas(seg.g, seg.count, w, seg.first == 0, st.v[0], sum);
    }
    /// The float path for a packet of segments in lock-step.
    static void accumulateLaneBlock(const LaneSegments& seg, float w, MeasureState* const* st, float* sum)
    {
        laneMaxDeltas(seg.g, seg, w, st, sum);
    }
    /// Over a span: unchanged when g cannot rise above the running max; g = 0 exactly
    /// when gMax is 0, which starts a ray at 0.
    static bool skipSpan(const SkipSpan& span, MeasureState& st)
    {
        if (span.first == 0) {
            if (span.gMax != 0.0f) return false;
            st.v[0] = 0.0f;
            return true;
        }
        return span.gMax <= st.v[0];
    }
    static bool isSaturated(const MeasureState& st, float, float gUpper) { return st.v[0] >= gUpper; }
};

}  // namespace ibatm
