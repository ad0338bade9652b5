/// @file label_boundary.h
/// @brief `label_boundary`: entering a labelled structure of interest (classified data)
///
/// A label (segmentation) volume is given beside the scalar volume. Its voxels that
/// belong to a structure of interest form a 0/1 mask m; m is resampled to the scalar
/// volume's grid in bind() and read trilinearly at each sample's position, so
///
///     δ_i = max(0, m(p_i) − m(p_{i−1}))
///
/// rises by 1 in total where a ray enters a structure: with weight 1, what lies in front
/// of a labelled structure stops hiding it. Like intensity_increase on the mask, the sum
/// over an entry does not depend on the step. Classified data as the source of importance
/// is the future work of Wan & Hansen 2010 (§8); the entry rule is the "importance
/// from segmentation" of Viola, Kanitsar & Gröller, "Importance-Driven Volume
/// Rendering", IEEE Visualization 2004.
///
/// Parameters (under `compositing.measures.label_boundary`):
/// - `labels`: a volume map as under `volume:` (`path:` .raw/.nrrd, relative to the
///   config file, or a `generator:`); dense volumes only. Its native voxel values are
///   the labels.
/// - `structures`: the label values of interest (integers; default: every non-zero label).
/// - `range: [lo, hi]`: instead of `structures`, every label value in [lo, hi] (for a
///   label map that is a thresholded field).
/// Without `labels` the structures are the voxels of the rendered volume whose s lies
/// in `range` (default [0.5, 1]): a threshold segmentation, for data that ship no label
/// map. An explicit label map in which nothing is selected is an error.
/// A label map of other dimensions than the volume is resampled by nearest neighbour,
/// its voxel-centre box laid onto the volume's.
///
/// @code{.yaml}
/// compositing:
///   weights: {label_boundary: 1.0}
///   measures: {label_boundary: {labels: {path: seg.nrrd}, structures: [3]}}
/// @endcode
#pragma once

#include "core/errors.h"
#include "core/lane_deltas.h"
#include "core/measure.h"
#include "core/param_dict.h"
#include "core/volume.h"
#include "core/voxel_field.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>
#include <sstream>

namespace ibatm {

class LabelBoundary : public SampleMeasure<LabelBoundary> {
public:
    static MeasureInfo describe()
    {
        return {"label_boundary", "entering a labelled structure of a label volume (classified data)",
                kNeedPosition, "previous structure mask m", "{labels: {generator: sphere, size: 12}, range: [0.5, 1]}"};
    }

    explicit LabelBoundary(ParamDict& p)
    {
        if (p.has("labels")) {
            const std::string base = std::filesystem::path(p.origin().file).parent_path().string();
            const Volume labels = loadVolume(p.child("labels"), base.empty() ? "." : base);
            if (!labels.dense) throw p.error("labels", "must be a dense volume (.raw, .nrrd or a generator)");
            mLabels = labels.dense;
        }
        const bool hasStructures = p.has("structures"), hasRange = p.has("range");
        if (hasStructures && !mLabels) throw p.error("structures", "needs a label volume (labels)");
        if (hasStructures && hasRange) throw p.error("range", "give either structures or range, not both");
        // Read only when given: a default recorded in the resolved config (`structures: []`)
        // would make that config fail here when read again.
        if (hasStructures)
            for (const int64_t v : p.getInts("structures", {})) mStructures.insert(v);
        mUseRange = hasRange || !mLabels;
        if (mUseRange) {
            const auto r = p.getDoubles("range", {0.5, 1.0}, 2);
            if (r[0] > r[1]) throw p.error("range", "the lower bound is above the upper bound");
            mRange = {r[0], r[1]};
        }
    }

    /// Resamples the structure mask to the volume's grid.
    std::shared_ptr<const Measure> bind(const Volume& volume) const override
    {
        auto bound = std::make_shared<LabelBoundary>(*this);
        VoxelField& mask = bound->mMask;
        if (!mLabels) {
            mask = voxelValues(volume);
            for (auto& v : mask.values) v = selected(v) ? 1.0f : 0.0f;
            return bound;
        }
        const auto& dims = volume.geometry().dims;
        const auto& ld = mLabels->geometry().dims;
        mask.dims = dims;
        mask.values.resize(size_t(dims[0] * dims[1] * dims[2]));
        int64_t inside = 0;
        for (int64_t k = 0; k < dims[2]; ++k)
            for (int64_t j = 0; j < dims[1]; ++j)
                for (int64_t i = 0; i < dims[0]; ++i) {
                    const double v = mLabels->raw().at(nearest(i, dims[0], ld[0]), nearest(j, dims[1], ld[1]),
                                                        nearest(k, dims[2], ld[2]));
                    const bool in = selected(v);
                    inside += in;
                    mask.values[mask.index(i, j, k)] = in ? 1.0f : 0.0f;
                }
        if (inside == 0)
            throw ValueError("label_boundary: no voxel of the label volume (" + mLabels->stats().source +
                             ") belongs to a structure of interest");
        return bound;
    }

    template <class Real>
    void first(const SegmentT<Real>& seg, MeasureStateT<Real>& st) const
    {
        st.v[0] = mMask.sample(seg.x[0], seg.y[0], seg.z[0]);
    }
    template <class Real>
    Real step(const SegmentT<Real>& seg, int i, MeasureStateT<Real>& st) const
    {
        const Real m = mMask.sample(seg.x[i], seg.y[i], seg.z[i]);
        const Real delta = std::max(Real(0), m - st.v[0]);
        st.v[0] = m;
        return delta;
    }

    /// The float path for a packet of segments in lock-step: m at every cell, then its
    /// rise from the previous sample.
    void accumulateLaneBlock(const LaneSegments& seg, float w, MeasureState* const* st, float* sum) const
    {
        alignas(64) float m[Segment::kCapacity * LaneSegments::kLanes];
        laneFieldValues(mMask, seg, m);
        lanePreviousDeltas(m, seg, w, st, sum, [](float v, float previous) { return std::max(0.0f, v - previous); });
    }

    std::string toString() const override
    {
        std::ostringstream os;
        os << "label_boundary(labels=" << (mLabels ? mLabels->stats().source : "the volume's s");
        if (mUseRange) os << ", range=[" << mRange[0] << ", " << mRange[1] << "]";
        for (const int64_t v : mStructures) os << ", structure " << v;
        os << ")";
        return os.str();
    }

private:
    /// Nearest label voxel of volume voxel i when n volume voxels map onto m label voxels.
    static int64_t nearest(int64_t i, int64_t n, int64_t m)
    {
        if (n == m) return i;
        if (n == 1 || m == 1) return 0;
        return std::clamp(int64_t(std::lround(double(i) * double(m - 1) / double(n - 1))), int64_t(0), m - 1);
    }
    bool selected(double v) const
    {
        if (mUseRange) return v >= mRange[0] && v <= mRange[1];
        if (mStructures.empty()) return v != 0;
        return std::nearbyint(v) == v && mStructures.count(int64_t(v)) != 0;
    }

    std::shared_ptr<const DenseField> mLabels;
    std::set<int64_t> mStructures;
    std::array<double, 2> mRange{0, 0};
    bool mUseRange = false;
    VoxelField mMask;  ///< 0/1 on the volume's grid, after bind()
};

}  // namespace ibatm
