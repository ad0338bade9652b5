/// @file iso_crossing.cpp
/// @brief `iso_crossing`: an example measure plugin — a ray crossing an iso-value upward
///
/// δ_i = 1 when s_{i−1} < level ≤ s_i, else 0: each time a ray enters the region above
/// the iso-value `level`, the opacity accumulated in front of it is lowered by the
/// weight, so every front-facing sheet of the iso-surface shows through the ones before
/// it. The number of crossings of a ray does not depend on the step, so the image
/// converges as Δ → 0. Related to the iso-surface sheets of Wan & Hansen 2010 §5 and the
/// layered iso-surfaces of Kindlmann & Durkin, "Semi-Automatic Generation of Transfer
/// Functions for Direct Volume Rendering", IEEE VolVis 1998.
///
/// Parameters: `level` (in [0, 1], default 0.5).
///
/// @code{.yaml}
/// plugins: [libiso_crossing.so]
/// compositing: {weights: {iso_crossing: 0.5}, measures: {iso_crossing: {level: 0.3}}}
/// @endcode
#include "core/lane_deltas.h"
#include "core/plugin_api.h"

#include <string>

namespace {

using namespace ibatm;

class IsoCrossing : public SampleMeasure<IsoCrossing> {
public:
    static MeasureInfo describe()
    {
        return {"iso_crossing", "a ray crossing the iso-value `level` upward (example plugin)", kNeedValue,
                "1 when the previous s was below level", "{level: 0.5}"};
    }
    explicit IsoCrossing(ParamDict& p) : mLevel(float(p.getDouble("level", 0.5)))
    {
        if (mLevel < 0 || mLevel > 1) throw p.error("level", "must be in [0, 1]");
    }

    template <class Real>
    void first(const SegmentT<Real>& seg, MeasureStateT<Real>& st) const
    {
        st.v[0] = seg.s[0] < Real(mLevel) ? Real(1) : Real(0);
    }
    template <class Real>
    Real step(const SegmentT<Real>& seg, int i, MeasureStateT<Real>& st) const
    {
        const Real below = seg.s[i] < Real(mLevel) ? Real(1) : Real(0);
        const Real delta = st.v[0] * (Real(1) - below);  // was below, is not any more
        st.v[0] = below;
        return delta;
    }
    /// Optional, for speed: the packet of 16 ray segments in lock-step (the kernel uses it
    /// when every active measure has one). "Below" at every cell, then the previous-sample
    /// loop of core/lane_deltas.h with step's operations, so the bits are step's.
    void accumulateLaneBlock(const LaneSegments& seg, float w, MeasureState* const* st, float* sum) const
    {
        alignas(64) float below[Segment::kCapacity * LaneSegments::kLanes];
        const int cells = seg.span * LaneSegments::kLanes;
        for (int b = 0; b < cells; ++b) below[b] = seg.s[b] < mLevel ? 1.0f : 0.0f;
        lanePreviousDeltas(below, seg, w, st, sum, [](float now, float before) { return before * (1.0f - now); });
    }
    /// Exact skipping: a span wholly below the level ends below it with no crossing; one
    /// wholly above ends above it, crossing only at its first sample if the ray came from
    /// below, which is allowed only where β cannot matter.
    bool skipSpan(const SkipSpan& span, MeasureState& st) const
    {
        if (span.sMax < mLevel) {
            st.v[0] = 1;
            return true;
        }
        if (span.sMin >= mLevel) {
            if (span.first > 0 && st.v[0] == 1 && !span.alphaZero) return false;
            st.v[0] = 0;
            return true;
        }
        return false;
    }

    std::string toString() const override { return "iso_crossing(level=" + std::to_string(mLevel) + ")"; }

private:
    float mLevel;
};

}  // namespace

IBATM_MEASURE_PLUGIN(registry)
{
    registry.add<IsoCrossing>();
}
