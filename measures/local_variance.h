/// @file local_variance.h
/// @brief `local_variance`: rise of the local variance of s above its running maximum
///
/// A regional property, precomputed once per volume in bind(): σ²(v) is the variance of
/// s over the (2r+1)³ voxels around voxel v (clipped at the faces), divided by its
/// largest value over the volume so that it lies in [0, 1]. It is read trilinearly at
/// each sample's position, and
///
///     δ_i = max(0, σ²(p_i) − max_{j<i} σ²(p_j))
///
/// like max_intensity on the variance field: textured, heterogeneous regions (boundaries
/// of structures, fine detail) lower the accumulated opacity in front of them, smooth
/// ones do not. Wan & Hansen 2010 §7 propose measures from global or regional
/// properties; local variance as a feature measure for volume classification is from
/// Lundström, Ljung & Ynnerman, "Local Histograms for Design of Transfer Functions in
/// Direct Volume Rendering", IEEE TVCG 12(6), 2006 (variance of the neighbourhood).
///
/// Parameters: `radius` (voxels, 1 … 16, default 2).
///
/// @code{.yaml}
/// compositing:
///   weights: {local_variance: 1.0}
///   measures: {local_variance: {radius: 2}}
/// @endcode
#pragma once

#include "core/lane_deltas.h"
#include "core/measure.h"
#include "core/param_dict.h"
#include "core/volume.h"
#include "core/voxel_field.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

namespace ibatm {

class LocalVariance : public SampleMeasure<LocalVariance> {
public:
    static MeasureInfo describe()
    {
        return {"local_variance", "rise of the neighbourhood variance of s above its running max (regional)",
                kNeedPosition, "running max of the variance field", "{radius: 1}"};
    }

    explicit LocalVariance(ParamDict& p) : mRadius(p.getInt("radius", 2))
    {
        if (mRadius < 1 || mRadius > 16) throw p.error("radius", "must be in [1, 16] voxels");
    }

    std::shared_ptr<const Measure> bind(const Volume& volume) const override
    {
        auto bound = std::make_shared<LocalVariance>(*this);
        bound->mVariance = varianceField(voxelValues(volume), mRadius);
        return bound;
    }

    template <class Real>
    void first(const SegmentT<Real>& seg, MeasureStateT<Real>& st) const
    {
        st.v[0] = mVariance.sample(seg.x[0], seg.y[0], seg.z[0]);
    }
    template <class Real>
    Real step(const SegmentT<Real>& seg, int i, MeasureStateT<Real>& st) const
    {
        const Real v = mVariance.sample(seg.x[i], seg.y[i], seg.z[i]);
        const Real delta = std::max(Real(0), v - st.v[0]);
        st.v[0] = std::max(st.v[0], v);
        return delta;
    }
    /// The float path for a packet of segments in lock-step: the field at every cell,
    /// then its running max.
    void accumulateLaneBlock(const LaneSegments& seg, float w, MeasureState* const* st, float* sum) const
    {
        alignas(64) float v[Segment::kCapacity * LaneSegments::kLanes];
        laneFieldValues(mVariance, seg, v);
        laneMaxDeltas(v, seg, w, st, sum);
    }
    /// The field is at most 1, so a running max of 1 can never rise again.
    bool isSaturated(const MeasureState& st, float, float) const { return st.v[0] >= 1.0f; }

    std::string toString() const override { return "local_variance(radius=" + std::to_string(mRadius) + ")"; }

    /// σ² over the clipped (2r+1)³ box around each voxel, divided by its maximum.
    static VoxelField varianceField(VoxelField values, int radius)
    {
        VoxelField out;
        out.dims = values.dims;
        const auto& d = out.dims;
        const size_t n = values.values.size();
        std::vector<float> mean = std::move(values.values);
        std::vector<float> meanSq(n);
        const tbb::blocked_range<size_t> all(0, n, 1 << 16);
        tbb::parallel_for(all, [&](const tbb::blocked_range<size_t>& r) {
            for (size_t v = r.begin(); v != r.end(); ++v) meanSq[v] = mean[v] * mean[v];
        });
        // The clipped box is a product of 1-D windows, so its mean is three 1-D means.
        for (int axis = 0; axis < 3; ++axis) {
            boxMean(mean, d, axis, radius);
            boxMean(meanSq, d, axis, radius);
        }
        out.values.resize(n);
        // A max is exact in any order, so the parallel reduction is deterministic.
        const float largest = tbb::parallel_reduce(
            all, 0.0f,
            [&](const tbb::blocked_range<size_t>& r, float m) {
                for (size_t v = r.begin(); v != r.end(); ++v) {
                    out.values[v] = std::max(0.0f, meanSq[v] - mean[v] * mean[v]);
                    m = std::max(m, out.values[v]);
                }
                return m;
            },
            [](float a, float b) { return std::max(a, b); });
        tbb::parallel_for(all, [&](const tbb::blocked_range<size_t>& r) {
            for (size_t v = r.begin(); v != r.end(); ++v)
                out.values[v] = largest > 0 ? std::min(1.0f, out.values[v] / largest) : 0.0f;
        });
        return out;
    }

private:
    /// Replaces `f` by its mean over [i−r, i+r] ∩ [0, n−1] along `axis` (prefix sums in
    /// double). Up to kBlock neighbouring lines go together, so that a pass along y or z
    /// reads memory in order instead of one voxel per cache line, and blocks of lines run
    /// on every core; each line's sums are the same operations in the same order.
    static void boxMean(std::vector<float>& f, const std::array<int64_t, 3>& d, int axis, int r)
    {
        constexpr int64_t kBlock = 64;
        const int64_t n = d[axis];
        const int64_t stride = axis == 0 ? 1 : (axis == 1 ? d[0] : d[0] * d[1]);
        const int64_t outers = d[0] * d[1] * d[2] / (n * stride);
        const int64_t blocks = (stride + kBlock - 1) / kBlock;
        tbb::parallel_for(tbb::blocked_range<int64_t>(0, outers * blocks), [&](const tbb::blocked_range<int64_t>& range) {
            std::vector<double> prefix(size_t((n + 1) * kBlock));
            for (int64_t t = range.begin(); t != range.end(); ++t) {
                // Lines inner … inner + width − 1 of this outer index: voxel i of line j
                // sits at base + j + i·stride.
                const int64_t outer = t / blocks, inner = (t % blocks) * kBlock;
                const int64_t width = std::min(kBlock, stride - inner), base = outer * stride * n + inner;
                for (int64_t j = 0; j < width; ++j) prefix[size_t(j)] = 0.0;
                for (int64_t i = 0; i < n; ++i)
                    for (int64_t j = 0; j < width; ++j)
                        prefix[size_t((i + 1) * kBlock + j)] = prefix[size_t(i * kBlock + j)] + f[size_t(base + j + i * stride)];
                for (int64_t i = 0; i < n; ++i) {
                    const int64_t lo = std::max<int64_t>(0, i - r), hi = std::min<int64_t>(n - 1, i + r);
                    for (int64_t j = 0; j < width; ++j)
                        f[size_t(base + j + i * stride)] = float(
                            (prefix[size_t((hi + 1) * kBlock + j)] - prefix[size_t(lo * kBlock + j)]) / double(hi - lo + 1));
                }
            }
        });
    }

    int mRadius;
    VoxelField mVariance;  ///< after bind()
};

}  // namespace ibatm
