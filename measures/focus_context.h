/// @file focus_context.h
/// @brief `focus_context`: importance rising toward a focus region (focus + context)
///
/// A focus region is a sphere (centre c, radius r) with a smooth falloff of width f
/// around it. Each sample has the importance
///
///     I(p) = 1 for |p − c| ≤ r, 0 for |p − c| ≥ r + f, smoothstep between,
///     δ_i  = max(0, I(p_i) − max_{j<i} I(p_j))
///
/// so a ray that approaches the focus lowers, step by step, the opacity accumulated
/// in the context in front of it, and one that misses it is plain DVR: the cut-away
/// of occluding context in Viola, Kanitsar & Gröller, "Importance-Driven Volume
/// Rendering", IEEE Visualization 2004, and "Importance-Driven Feature Enhancement in
/// Volume Visualization", IEEE TVCG 11(4), 2005, in the form of an accumulated-
/// transparency modulation (Wan & Hansen 2010 eq. 4). A running max, like eq. 3, so
/// the total δ along a ray does not depend on the step.
///
/// Parameters: `center` ([0.5, 0.5, 0.5]), `radius` (0.15), `falloff` (0.15), and
/// `space`: `normalised` (default: the centre in fractions of the voxel-centre box, the
/// radius and falloff in fractions of its diagonal L) or `world` (world units).
///
/// @code{.yaml}
/// compositing:
///   weights: {focus_context: 1.0}
///   measures: {focus_context: {center: [0.5, 0.4, 0.6], radius: 0.1, falloff: 0.2}}
/// @endcode
#pragma once

#include "core/lane_deltas.h"
#include "core/measure.h"
#include "core/param_dict.h"
#include "core/volume.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <sstream>

namespace ibatm {

class FocusContext : public SampleMeasure<FocusContext> {
public:
    static MeasureInfo describe()
    {
        return {"focus_context", "rise of a focus-region importance above its running max (Viola et al. 2004)",
                kNeedPosition, "running max of the focus importance I", "{radius: 0.2, falloff: 0.3}"};
    }

    explicit FocusContext(ParamDict& p)
    {
        mWorld = p.getChoice("space", "normalised", {"normalised", "world"}) == "world";
        const auto c = p.getDoubles("center", {0.5, 0.5, 0.5}, 3);
        mCenter = {c[0], c[1], c[2]};
        mRadius = p.getDouble("radius", 0.15);
        mFalloff = p.getDouble("falloff", 0.15);
        if (mRadius < 0) throw p.error("radius", "must be ≥ 0");
        if (mFalloff < 0) throw p.error("falloff", "must be ≥ 0");
        if (mRadius + mFalloff <= 0) throw p.error("falloff", "radius + falloff must be > 0");
    }

    /// Puts the centre into box-local index coordinates and the radii into world units.
    std::shared_ptr<const Measure> bind(const Volume& volume) const override
    {
        auto bound = std::make_shared<FocusContext>(*this);
        const VolumeGeometry& g = volume.geometry();
        const double scale = mWorld ? 1.0 : g.diagonal();
        for (int a = 0; a < 3; ++a) {
            bound->mSpacing[a] = g.spacing[a];
            bound->mLocalCenter[a] = mWorld ? (mCenter[a] - g.origin[a]) / g.spacing[a] - double(g.indexMin[a])
                                            : mCenter[a] * double(g.dims[a] - 1);
        }
        bound->mInner = mRadius * scale;
        bound->mOuter = (mRadius + mFalloff) * scale;
        return bound;
    }

    template <class Real>
    void first(const SegmentT<Real>& seg, MeasureStateT<Real>& st) const
    {
        st.v[0] = importance(seg.x[0], seg.y[0], seg.z[0]);
    }
    template <class Real>
    Real step(const SegmentT<Real>& seg, int i, MeasureStateT<Real>& st) const
    {
        const Real imp = importance(seg.x[i], seg.y[i], seg.z[i]);
        const Real delta = std::max(Real(0), imp - st.v[0]);
        st.v[0] = std::max(st.v[0], imp);
        return delta;
    }
    /// The float path for a packet of segments in lock-step: I at every cell, then its
    /// running max as max_intensity takes s's.
    void accumulateLaneBlock(const LaneSegments& seg, float w, MeasureState* const* st, float* sum) const
    {
        alignas(64) float imp[Segment::kCapacity * LaneSegments::kLanes];
        lanePositionValues(seg, imp, [this](float x, float y, float z) { return importance(x, y, z); });
        laneMaxDeltas(imp, seg, w, st, sum);
    }
    /// I ≤ 1, so once the ray has reached the focus nothing can rise again.
    bool isSaturated(const MeasureState& st, float, float) const { return st.v[0] >= 1.0f; }

    std::string toString() const override
    {
        std::ostringstream os;
        os << "focus_context(space=" << (mWorld ? "world" : "normalised") << ", center=[" << mCenter[0] << ", "
           << mCenter[1] << ", " << mCenter[2] << "], radius=" << mRadius << ", falloff=" << mFalloff << ")";
        return os.str();
    }

private:
    template <class Real>
    Real importance(Real x, Real y, Real z) const
    {
        const Real dx = (x - Real(mLocalCenter[0])) * Real(mSpacing[0]);
        const Real dy = (y - Real(mLocalCenter[1])) * Real(mSpacing[1]);
        const Real dz = (z - Real(mLocalCenter[2])) * Real(mSpacing[2]);
        const Real r = std::sqrt(dx * dx + dy * dy + dz * dz);
        const Real t = (Real(mOuter) - r) / (Real(mOuter) - Real(mInner));
        const Real smooth = t * t * (Real(3) - Real(2) * t);  // smoothstep: no kink at either edge
        // Selects, not branches, so the lane loop vectorises (t is unused outside the falloff).
        return r <= Real(mInner) ? Real(1) : (r >= Real(mOuter) ? Real(0) : smooth);
    }

    bool mWorld = false;
    std::array<double, 3> mCenter{0.5, 0.5, 0.5};
    double mRadius = 0.15, mFalloff = 0.15;
    std::array<double, 3> mLocalCenter{0, 0, 0}, mSpacing{1, 1, 1};  ///< after bind()
    double mInner = 0, mOuter = 0;                                    ///< world units, after bind()
};

}  // namespace ibatm
