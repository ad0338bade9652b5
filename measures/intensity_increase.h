/// @file intensity_increase.h
/// @brief `intensity_increase`: rise of s from the previous sample (eq. 7)
///
/// δ_i = max(0, s_i − s_{i−1}). Wan & Hansen 2010 eq. 7.
///
/// @code{.yaml}
/// compositing:
///   mode: ibatm
///   weights: {intensity_increase: 1.0}
/// @endcode
#pragma once

#include "core/lane_deltas.h"
#include "core/measure.h"

#include <algorithm>
#include <cmath>

namespace ibatm {

struct IntensityIncrease : SampleMeasure<IntensityIncrease> {
    static MeasureInfo describe()
    {
        return {"intensity_increase", "rise of s from the previous sample (eq. 7)", kNeedValue, "previous s", ""};
    }
    template <class Real>
    static void first(const SegmentT<Real>& seg, MeasureStateT<Real>& st)
    {
        st.v[0] = seg.s[0];
    }
    /// δ: the rise of x over the previous sample (one formula for the segment and lane paths).
    template <class Real>
    static Real delta(Real x, Real previous)
    {
        return std::max(Real(0), x - previous);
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
    /// Over a constant span v: δ is max(0, v − previous) at its first sample, then 0.
    static bool skipSpan(const SkipSpan& span, MeasureState& st)
    {
        if (span.sMin != span.sMax) return false;
        if (span.first != 0 && span.sMin > st.v[0] && !span.alphaZero) return false;
        st.v[0] = span.sMin;
        return true;
    }
};

}  // namespace ibatm
