/// @file max_intensity.h
/// @brief `max_intensity`: rise of s above its running maximum (MIDA, eq. 3)
///
/// δ_i = max(0, s_i − max_{j<i} s_j). Wan & Hansen 2010 eq. 3; Bruckner & Gröller 2009.
///
/// @code{.yaml}
/// compositing:
///   mode: ibatm
///   weights: {max_intensity: 1.0}
/// @endcode
#pragma once

#include "core/measure.h"
#include "core/lane_deltas.h"
#include "core/prefix_max.h"

#include <algorithm>
#include <cmath>

namespace ibatm {

struct MaxIntensity : SampleMeasure<MaxIntensity> {
    static MeasureInfo describe()
    {
        return {"max_intensity", "rise of s above its running maximum (MIDA, eq. 3)", kNeedValue, "running max of s", ""};
    }
    template <class Real>
    static void first(const SegmentT<Real>& seg, MeasureStateT<Real>& st)
    {
        st.v[0] = seg.s[0];
    }
    template <class Real>
    static Real step(const SegmentT<Real>& seg, int i, MeasureStateT<Real>& st)
    {
        const Real delta = std::max(Real(0), seg.s[i] - st.v[0]);
        st.v[0] = std::max(st.v[0], seg.s[i]);
        return delta;
    }
    /// The float path for a whole segment: the same δ, 16 samples at a time.
    static void accumulateRun(const Segment& seg, float w, MeasureState& st, float* sum)
    {
        prefixMaxDeltas(seg.s, seg.count, w, seg.first == 0, st.v[0], sum);
    }
    /// The float path for a packet of segments in lock-step.
    static void accumulateLaneBlock(const LaneSegments& seg, float w, MeasureState* const* st, float* sum)
    {
        laneMaxDeltas(seg.s, seg, w, st, sum);
    }
    /// Over a span: unchanged when it cannot rise above the running max; from the
    /// ray's start, or where β does not matter, a constant span sets it.
    static bool skipSpan(const SkipSpan& span, MeasureState& st)
    {
        if (span.first == 0) {
            if (span.sMin != span.sMax) return false;
            st.v[0] = span.sMin;
            return true;
        }
        if (span.sMax <= st.v[0]) return true;
        if (span.alphaZero && span.sMin == span.sMax) {
            st.v[0] = span.sMin;
            return true;
        }
        return false;
    }
    static bool isSaturated(const MeasureState& st, float sUpper, float) { return st.v[0] >= sUpper; }
};

}  // namespace ibatm
