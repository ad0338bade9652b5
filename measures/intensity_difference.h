/// @file intensity_difference.h
/// @brief `intensity_difference`: change of s from the previous sample (eq. 8)
///
/// δ_i = |s_i − s_{i−1}|. Wan & Hansen 2010 eq. 8.
///
/// @code{.yaml}
/// compositing:
///   mode: ibatm
///   weights: {intensity_difference: 1.0}
/// @endcode
#pragma once

#include "core/lane_deltas.h"
#include "core/measure.h"

#include <algorithm>
#include <cmath>

namespace ibatm {

struct IntensityDifference : SampleMeasure<IntensityDifference> {
    static MeasureInfo describe()
    {
        return {"intensity_difference", "change of s from the previous sample (eq. 8)", kNeedValue, "previous s", ""};
    }
    template <class Real>
    static void first(const SegmentT<Real>& seg, MeasureStateT<Real>& st)
    {
        st.v[0] = seg.s[0];
    }
    /// δ: the change of x from the previous sample (one formula for the segment and lane paths).
    template <class Real>
    static Real delta(Real x, Real previous)
    {
        return std::abs(x - previous);
    }
    template <class Real>
    static Real step(const SegmentT<Real>& seg, int i, MeasureStateT<Real>& st)
    {
        const Real d = delta(seg.s[i], st.v[0]);
        st.v[0] = seg.s[i];
        return d;
    }
    /// The float path for a packet of segments in lock-step.
    static void accumulateLaneBlock(const LaneSegments& seg, float w, MeasureState* const* st, float* sum)
    {
        lanePreviousDeltas(seg.s, seg, w, st, sum, [](float x, float previous) { return delta(x, previous); });
    }
    /// Over a constant span v: δ is |v − previous| at its first sample, then 0.
    static bool skipSpan(const SkipSpan& span, MeasureState& st)
    {
        if (span.sMin != span.sMax) return false;
        if (span.first != 0 && span.sMin != st.v[0] && !span.alphaZero) return false;
        st.v[0] = span.sMin;
        return true;
    }
};

}  // namespace ibatm
