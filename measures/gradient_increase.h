/// @file gradient_increase.h
/// @brief `gradient_increase`: rise of g from the previous sample (eq. 6)
///
/// δ_i = max(0, g_i − g_{i−1}). Wan & Hansen 2010 eq. 6.
///
/// @code{.yaml}
/// compositing:
///   mode: ibatm
///   weights: {gradient_increase: 1.0}
/// @endcode
#pragma once

#include "core/lane_deltas.h"
#include "core/measure.h"

#include <algorithm>
#include <cmath>

namespace ibatm {

struct GradientIncrease : SampleMeasure<GradientIncrease> {
    static MeasureInfo describe()
    {
        return {"gradient_increase", "rise of g from the previous sample (eq. 6)", kNeedGradient, "previous g", ""};
    }
    template <class Real>
    static void first(const SegmentT<Real>& seg, MeasureStateT<Real>& st)
    {
        st.v[0] = seg.g[0];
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
        const Real d = delta(seg.g[i], st.v[0]);
        st.v[0] = seg.g[i];
        return d;
    }
    /// The float path for a packet of segments in lock-step.
    static void accumulateLaneBlock(const LaneSegments& seg, float w, MeasureState* const* st, float* sum)
    {
        lanePreviousDeltas(seg.g, seg, w, st, sum, [](float x, float previous) { return delta(x, previous); });
    }
    /// Over a span where g = 0 exactly (gMax = 0): δ = max(0, 0 − previous) = 0, and
    /// the state ends at 0.
    static bool skipSpan(const SkipSpan& span, MeasureState& st)
    {
        if (span.gMax != 0.0f) return false;
        st.v[0] = 0.0f;
        return true;
    }
};

}  // namespace ibatm
