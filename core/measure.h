/// @file measure.h
/// @brief The importance-measure interface: one virtual call per ray segment.
///
/// SPEC §4: every measure is a small state machine (a running maximum, or the
/// previous sample) producing one importance difference δ per sample. The kernel
/// samples up to Segment::kCapacity samples of a ray into a stack SoA buffer, then
/// asks each active measure to add w·δ for all of them into one sum array (eq. 10).
/// That is STYLE.md §2's second shape: one virtual call per segment, none per sample,
/// no allocation per ray, and the author writes only a per-sample `step`.
///
/// @code
/// struct MyMeasure : SampleMeasure<MyMeasure> {
///     static MeasureInfo describe();
///     explicit MyMeasure(ParamDict&);  // optional: parameters (else default-constructed)
///     template <class Real> static void first(const SegmentT<Real>&, MeasureStateT<Real>&);
///     template <class Real> static Real step(const SegmentT<Real>&, int i, MeasureStateT<Real>&);
///     // optional, a vectorised float path (same bits as step): accumulateRun for one
///     // segment, accumulateLaneBlock for a packet of segments in lock-step;
///     // optional, for exact empty-space skipping and early termination:
///     static bool skipSpan(const SkipSpan&, MeasureState&);
///     static bool isSaturated(const MeasureState&, float sUpper, float gUpper);
/// };
/// @endcode
/// The same `step` is instantiated for float (the fast path) and double (the
/// reference path), so the two can only differ by rounding.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace ibatm {

struct Volume;

/// What a measure reads from a sample (the renderer computes only what is needed).
enum MeasureNeeds : uint32_t {
    kNeedValue = 1u << 0,     ///< s
    kNeedGradient = 1u << 1,  ///< g (normalised gradient magnitude)
    kNeedDepth = 1u << 2,     ///< d (depth along the ray / L)
    kNeedPosition = 1u << 3,  ///< x, y, z (the sample's box-local index position)
};

struct MeasureInfo {
    std::string name;         ///< registry name = YAML key = file name in measures/
    std::string description;  ///< one line for `ibatm measures`
    uint32_t needs = 0;       ///< MeasureNeeds bits
    std::string state;        ///< what the state holds ("running max of s", "previous g")
    /// A YAML map of parameters that make the measure valid ("" = none needed): the
    /// generic test suites build every registered measure from it, so a measure with a
    /// required parameter (a label map) is tested like the others.
    std::string example;
};

/// A run of consecutive samples of one ray, structure of arrays.
template <class Real>
struct SegmentT {
    static constexpr int kCapacity = 64;
    int count = 0;           ///< samples in this segment
    int64_t first = 0;       ///< index on the ray of sample 0 of this segment
    Real stepOverL = 0;      ///< Δ / L, the depth increment per sample
    alignas(64) Real s[kCapacity];
    alignas(64) Real g[kCapacity];
    alignas(64) Real d[kCapacity];
    alignas(64) Real x[kCapacity];  ///< box-local index coordinates (kNeedPosition)
    alignas(64) Real y[kCapacity];
    alignas(64) Real z[kCapacity];
};

/// Per-ray state of one measure, trivially copyable, carried across segments.
template <class Real>
struct MeasureStateT {
    Real v[4];
};

/// A run of samples that the renderer may skip (empty-space skipping): every sample's
/// opacity is 0, its s lies in [sMin, sMax] and its g in [0, gMax].
struct SkipSpan {
    int64_t first = 0;   ///< index on the ray of the span's first sample
    int64_t count = 0;   ///< samples in the span
    float sMin = 0, sMax = 0;
    float gMax = 0;
    bool alphaZero = false;  ///< α_dst is 0 before the span, so β cannot matter in it
};

/// The segments of a packet of rays in lock-step, in the kernel's block layout: lane
/// l's sample i at [i·kLanes + l]. Lane l's row i belongs to its ray when i < count[l];
/// the row with first[l] + i == 0 starts the ray.
struct LaneSegments {
    static constexpr int kLanes = 16;
    int lanes = 0;  ///< lanes in use (count[l] = 0 beyond)
    int span = 0;   ///< rows in the block
    const float* s = nullptr;
    const float* g = nullptr;  ///< null unless the kernel samples gradients
    const int64_t* first = nullptr;  ///< kLanes entries
    const int* count = nullptr;      ///< kLanes entries
    const float* stepOverL = nullptr;  ///< kLanes entries: Δ / L of each lane's ray
    /// Box-local positions in the block layout (null unless a measure needs kNeedPosition);
    /// every cell of the span rows holds a finite position, also past a lane's count.
    const float* x = nullptr;
    const float* y = nullptr;
    const float* z = nullptr;
};

using Segment = SegmentT<float>;
using SegmentD = SegmentT<double>;
using MeasureState = MeasureStateT<float>;
using MeasureStateD = MeasureStateT<double>;

/// Base of every measure. Instances are immutable and shared by all threads.
class Measure {
public:
    virtual ~Measure() = default;
    virtual const MeasureInfo& info() const = 0;

    /// Adds w·δ_i to sum[i] for every sample of the segment and advances the state.
    /// The segment with first == 0 starts the ray: δ_0 = 0 and the state starts there.
    virtual void accumulate(const Segment& seg, float w, MeasureState& st, float* sum) const = 0;
    virtual void accumulate(const SegmentD& seg, double w, MeasureStateD& st, double* sum) const = 0;

    /// Whether accumulateLanes() is implemented; then the kernel uses it for every packet.
    virtual bool hasLanePath() const { return false; }
    /// The float path for a packet of segments at once (vectorised across the lanes):
    /// adds w·δ to sum[i·kLanes + l] for each lane's rows, advancing *st[l], with the
    /// same bits as accumulate() on each lane's segment.
    virtual void accumulateLanes(const LaneSegments& seg, float w, MeasureState* const* st, float* sum) const
    {
        (void)seg, (void)w, (void)st, (void)sum;
    }

    /// Advances the state over a span without its samples, when that is exact: the
    /// state after the span must equal the sampled one and, unless span.alphaZero,
    /// every δ in the span must be 0. Returns false (state untouched) when it cannot;
    /// the span is then sampled. The default never skips.
    virtual bool skip(const SkipSpan& span, MeasureState& st) const
    {
        (void)span, (void)st;
        return false;
    }

    /// True when no later sample with s ≤ sUpper and g ≤ gUpper can have δ > 0, so
    /// early ray termination becomes exact. The default is never.
    virtual bool saturated(const MeasureState& st, float sUpper, float gUpper) const
    {
        (void)st, (void)sUpper, (void)gUpper;
        return false;
    }

    /// A copy of this measure bound to the volume about to be rendered, for measures
    /// that precompute something from it (a regional property, a label map resampled
    /// to its grid); null when the measure needs nothing (the default). render() calls
    /// it once per render, before any sample, on one thread.
    virtual std::shared_ptr<const Measure> bind(const Volume& volume) const
    {
        (void)volume;
        return nullptr;
    }

    /// The measure's resolved parameters, for logs and provenance.
    virtual std::string toString() const { return info().name; }
};

/// CRTP adapter: turns a per-sample `Derived::step` into the segment-wise interface,
/// so the compiler inlines the step into a tight loop. `first`, `step`, `skipSpan` and
/// `isSaturated` may be static (a measure without parameters) or const members (a
/// measure that reads its parameters or a field precomputed in bind()).
template <class Derived>
class SampleMeasure : public Measure {
public:
    const MeasureInfo& info() const override
    {
        static const MeasureInfo kInfo = Derived::describe();
        return kInfo;
    }
    void accumulate(const Segment& seg, float w, MeasureState& st, float* sum) const override
    {
        // A measure may provide a vectorised float path with the same bits as `step`.
        if constexpr (requires { Derived::accumulateRun(seg, w, st, sum); })
            Derived::accumulateRun(seg, w, st, sum);
        else
            run(seg, w, st, sum);
    }
    void accumulate(const SegmentD& seg, double w, MeasureStateD& st, double* sum) const override
    {
        run(seg, w, st, sum);
    }
    bool hasLanePath() const override
    {
        return requires(const Derived& d, const LaneSegments& seg, float w, MeasureState* const* st, float* sum) {
            d.accumulateLaneBlock(seg, w, st, sum);
        };
    }
    void accumulateLanes(const LaneSegments& seg, float w, MeasureState* const* st, float* sum) const override
    {
        if constexpr (requires(const Derived& d) { d.accumulateLaneBlock(seg, w, st, sum); })
            self().accumulateLaneBlock(seg, w, st, sum);
    }
    bool skip(const SkipSpan& span, MeasureState& st) const override
    {
        if constexpr (requires(const Derived& d) { d.skipSpan(span, st); })
            return self().skipSpan(span, st);
        else
            return false;
    }
    bool saturated(const MeasureState& st, float sUpper, float gUpper) const override
    {
        if constexpr (requires(const Derived& d) { d.isSaturated(st, sUpper, gUpper); })
            return self().isSaturated(st, sUpper, gUpper);
        else
            return false;
    }

private:
    const Derived& self() const { return static_cast<const Derived&>(*this); }

    template <class Real>
    void run(const SegmentT<Real>& seg, Real w, MeasureStateT<Real>& st, Real* sum) const
    {
        const Derived& m = self();
        int i0 = 0;
        if (seg.first == 0 && seg.count > 0) {
            m.first(seg, st);  // δ_0 = 0
            i0 = 1;
        }
        for (int i = i0; i < seg.count; ++i) sum[i] += w * m.step(seg, i, st);
    }
};

}  // namespace ibatm
