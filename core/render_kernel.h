/// @file render_kernel.h
/// @brief The fast path (SPEC §3–4, MODEL.md §5): packets of neighbouring rays, in segments.
///
/// Up to kPacket rays of a 4 × 4 block of pixels are marched together (lanes), one
/// segment of up to Segment::kCapacity samples at a time, each lane from its own next
/// sample (after whatever it could skip). Sampling runs across the lanes (their samples
/// are neighbours in the volume, so the gathers stay in cache, with the block's corner
/// lanes prefetched ahead); then the segments are classified, the active measures add
/// w·δ (across the lanes at once when every measure has a lane path, else one virtual
/// call per measure and ray segment, none per sample), and composited in a lock-step
/// loop, each ray's state carried to its next segment. The sampler is a template
/// parameter (DenseSampler, VdbField::Sampler) so sampling inlines; the mode is chosen
/// per segment, never per sample.
///
/// This header holds the class and its packet loop. The other members are defined, as
/// `inline` templates that inline just as if defined in the class, in the headers
/// included at its end, one job each: render_kernel_skipping.h, render_kernel_sampling.h,
/// render_kernel_compositing.h (dvr, ibatm), render_kernel_mida.h and
/// render_kernel_projection.h (the projection modes and the pixel).
#pragma once

#include "core/camera.h"
#include "core/dense_sampler.h"
#include "core/lane_deltas.h"
#include "core/lane_shading.h"
#include "core/macro_grid.h"
#include "core/render_settings.h"
#include "core/select_bits.h"
#include "core/skip_cells.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace ibatm {

/// Colour contribution below which early ray termination stops a `dvr` ray: the rest
/// of the ray can change no channel by more than this (tested in skipping tests).
inline constexpr float kTerminationTolerance = 1e-6f;

template <class Sampler>
class RayKernel {
public:
    static constexpr int kPacket = DenseSampler::Lanes::kMax;
    static_assert(kPacket == kShadingLanes, "lane_shading.h shades a row of the packet at once");

    /// @param macro  min–max cells, for early termination's bounds.
    /// @param cells  the same cells as this render's skipping sees them; null (or
    ///               settings.skipping off) renders every sample.
    RayKernel(const RenderSettings& settings, const Sampler& sampler, const VolumeGeometry& geom,
              const MacroGrid* macro, const SkipCells* cells)
        : mSettings(settings), mSampler(sampler), mInputs(requiredInputs(settings))
        , mMacro(settings.skipping && cells ? macro : nullptr), mCells(mMacro ? cells : nullptr)
    {
        mMinSpacing = geom.minSpacing();
        mDiagonal = geom.diagonal();
        for (const auto& m : canonicalOrder(settings.compositing.measures)) {
            mMeasures.push_back(m.measure.get());
            // Weights past the float range would become +Inf, and Inf·0 = NaN where δ = 0;
            // FLT_MAX already saturates β at 0 wherever δ > 0.
            mWeights.push_back(float(std::min(m.weight, double(std::numeric_limits<float>::max()))));
        }
        mStates.resize(mMeasures.size() * kPacket);
        mTrial.resize(mMeasures.size());
        const Mode mode = settings.compositing.mode;
        mComposites = mode == Mode::Dvr || mode == Mode::Ibatm || mode == Mode::Mida;
        mShade = settings.shading.enabled && mComposites;
        mGrey = settings.transfer.isRamp();
        // Bound on any source colour, for exact early termination in dvr.
        double maxColour = 1.0;
        for (const auto& p : settings.transfer.points) maxColour = std::max({maxColour, p[1], p[2], p[3]});
        if (mShade) {
            maxColour = maxColour * (settings.shading.ambient + settings.shading.diffuse) +
                        settings.shading.specular;
        }
        mMaxColour = float(maxColour);
        // Termination is exact only while nothing can lower α_dst again: no β modulation.
        mTerminate = settings.skipping &&
                     (mode == Mode::Dvr || (mode == Mode::Ibatm && mMeasures.empty()));
        // With measures, termination also needs every measure saturated: no sample left
        // on the ray (s and g bounded by the volume's maxima) can raise a δ above 0.
        mTerminateSaturated = settings.skipping && mode == Mode::Ibatm && !mMeasures.empty() && mMacro;
        mLaneMeasures = std::all_of(mMeasures.begin(), mMeasures.end(), [](const Measure* m) { return m->hasLanePath(); });
        mClipToOpaque = mCells && (mode == Mode::Dvr || (mode == Mode::Ibatm && mMeasures.empty()));
        mClipToNonZero = mCells && (mode == Mode::Mip || mode == Mode::Minip);
        mSkipEmptyEnds = mCells && mode == Mode::Ibatm && !mMeasures.empty();
        mWalk = mCells && crossesSpans(mode);
        mWalkTransparentOnly = mode == Mode::Dvr || mode == Mode::Ibatm;
    }

    /// Renders rays[0..n) (n ≤ kPacket) into out[r][0..4) (RGBA); returns the samples
    /// evaluated. Each ray's result is the same whatever rays share its packet.
    int64_t renderPacket(const RaySamples* rays, int n, float* const* out)
    {
        for (int r = 0; r < n; ++r) startRay(rays[r], r);
        int64_t evaluated = 0;
        for (;;) {
            // Each ray resumes at its own next sample, after whatever it could skip.
            PacketSegments seg;
            for (int r = 0; r < n; ++r) {
                if (mRayState[r].done) continue;
                skipAhead(r);
                seg.add(r, mRayState[r]);
            }
            if (seg.nl == 0) break;
            evaluated += sampleSegments(seg);
            if (mComposites) {
                compositePacket(seg.lanes, seg.firsts, seg.counts, seg.nl, seg.span);
            } else if (const Mode mode = mSettings.compositing.mode; mode == Mode::Mip || mode == Mode::Minip) {
                projectLanes(mBlockS, seg.lanes, seg.counts, seg.nl, seg.span, mode == Mode::Mip);
            } else if (mode == Mode::Mgmp) {
                projectLanes(mBlockG, seg.lanes, seg.counts, seg.nl, seg.span, true);
            } else {
                for (int l = 0; l < seg.nl; ++l) {
                    loadSegment(seg.lanes[l], l, seg.firsts[l], seg.counts[l]);
                    project(mRayState[seg.lanes[l]], seg.counts[l]);
                }
            }
        }
        for (int r = 0; r < n; ++r) finish(r, out[r]);
        return evaluated;
    }

    int64_t renderRay(const RaySamples& ray, float out[4])
    {
        float* o[1] = {out};
        return renderPacket(&ray, 1, o);
    }

private:
    // The batch kernel (batch_kernel.h) walks and samples with this kernel's code and
    // composites many renders from it.
    template <class> friend class BatchKernel;

    /// A ray's samples as its walk through the macro cells locates them: at the positions
    /// the samplers take (RaySamples::floatPosition).
    struct Walk {
        RaySamples::FloatSteps at{};
        float perStep[3] = {0, 0, 0};  // 1 / step (0 along an axis the ray does not move)
        int64_t lastSample = -1;
        Walk() = default;
        explicit Walk(const RaySamples& ray) : at(ray.floatSteps()), lastSample(ray.count - 1)
        {
            for (int a = 0; a < 3; ++a) perStep[a] = at.step[a] != 0.0f ? 1.0f / at.step[a] : 0.0f;
        }
    };

    /// What a ray carries from one segment to the next.
    struct RayState {
        bool done = false;
        int64_t next = 0;                    // the next sample to process
        int64_t end = 0;                     // one past the last sample that can matter
        float c[3] = {0, 0, 0}, alpha = 0;  // composite modes
        float runMax = 0;                    // mida: running max of s
        float mipS = -1, mipRgb[3] = {0, 0, 0};  // mida γ > 0: the MIP half
        float best = -1;                     // mip, attenuated_mip; minip starts at 2
        float gMax = 0;                      // mgmp
        double sum[3] = {0, 0, 0};           // average
        double attenuationSum = 0;           // attenuated_mip: Δ_vox·Σ_{j<i} s_j
        float sUpper = -1, gUpper = -1;      // bounds on the rest of the ray (saturated())
        int64_t emptyFrom = INT64_MAX;       // samples from here on lie in empty cells
        int64_t failedTo[MacroGrid::kLevels] = {-1, -1, -1};  // per coarse level: the last sample
                                                                  // of the cell that could not be crossed
        Walk walk;
    };

    /// The rays of one step of the packet loop that have samples left: ray lanes[l]'s next
    /// segment is [firsts[l], firsts[l] + counts[l]), span the longest.
    struct PacketSegments {
        int lanes[kPacket], nl = 0, span = 0;
        int64_t firsts[kPacket];
        int counts[kPacket];
        /// Adds ray r's next segment, if it has samples left.
        void add(int r, const RayState& st)
        {
            if (st.next >= st.end) return;
            firsts[nl] = st.next;
            counts[nl] = int(std::min<int64_t>(Segment::kCapacity, st.end - st.next));
            span = std::max(span, counts[nl]);
            lanes[nl++] = r;
        }
    };

    /// Sets up ray r of the packet: its state, and the samples it can start and end at.
    void startRay(const RaySamples& ray, int r)
    {
        mRays[r] = &ray;
        mRayState[r] = RayState{};
        mRayState[r].walk = Walk(ray);
        if (mSettings.compositing.mode == Mode::Minip) mRayState[r].best = 2.0f;  // above any s
        RayState& st = mRayState[r];
        st.end = ray.count;
        // dvr changes nothing over transparent samples, mip and minip only fold in a
        // 0 over samples that are all 0: start and end in the box of the cells that matter.
        if (mClipToOpaque) mCells->clip(ray, SkipCells::Keep::Opaque, st.next, st.end);
        if (mClipToNonZero) {
            mCells->clip(ray, SkipCells::Keep::NonZero, st.next, st.end);
            if (st.next > 0 || st.end < ray.count)
                st.best = mSettings.compositing.mode == Mode::Mip ? std::max(st.best, 0.0f) : std::min(st.best, 0.0f);
        }
        for (size_t m = 0; m < mMeasures.size(); ++m) state(m, r) = MeasureState{};
        if (mSkipEmptyEnds) skipLeadingEmpty(r);
    }

    MeasureState& state(size_t m, int r) { return mStates[m * kPacket + size_t(r)]; }
    /// The state of the ray in lane l of lanes[0..nl); idle lanes (l ≥ nl) repeat lane 0.
    const RayState& laneState(const int* lanes, int nl, int l) const { return mRayState[lanes[l < nl ? l : 0]]; }
    /// Δ / Δ0 of ray r: the exponent of its opacity correction.
    float exponentOf(int r) const { return float(mRays[r]->stepWorld / mMinSpacing); }
    /// Δ / L of ray r: the depth measure's increment per sample.
    float stepOverL(int r) const { return mDiagonal > 0 ? float(mRays[r]->stepWorld / mDiagonal) : 0.0f; }

    // Empty-space skipping (MODEL.md §8) and the bounds for early termination:
    // render_kernel_skipping.h.
    void skipAhead(int r);
    void skipEmpty(int r);
    void skipLeadingEmpty(int r);
    void skipTrailingEmpty(int r);
    static SkipSpan emptySpan(int64_t first, int64_t count, bool alphaZero);
    bool tryCross(int r, const SkipCells::Cell& cell, int64_t last);
    int64_t lastInCell(const Walk& w, int64_t k, const float p[3], int level, int64_t cell[3]) const;
    bool cross(int r, const SkipSpan& span, bool transparent);
    bool saturated(int r);

    // Sampling the packet's segments into the block: render_kernel_sampling.h.
    int64_t sampleSegments(const PacketSegments& seg);
    void samplePacket(const int* lanes, const int64_t* firsts, int nl, int span);
    void lanePositions(int span);
    void gradientMagnitudes(int cells);
    void loadSegment(int r, int l, int64_t first, int n);

    // dvr, ibatm (and mida's classification): classification, β and compositing in
    // lock-step: render_kernel_compositing.h.
    /// Where compositeLanes takes α_src and c_src: the classified block, or the grey ramp
    /// applied to s (and g) in the loop itself.
    enum class Classify { Block, Grey, GreyWithG };
    struct GreyRamp;
    void compositePacket(const int* lanes, const int64_t* firsts, const int* counts, int nl, int span);
    template <bool Modulate>
    void compositeWith(const int* lanes, const int* counts, int nl, int span, bool fused);
    void modulateLanes(const int* lanes, const int64_t* firsts, const int* counts, int nl, int span);
    /// The per-lane arrays that laneSegments' LaneSegments points to.
    struct LaneArrays {
        alignas(64) int64_t first[kPacket] = {};
        alignas(64) int count[kPacket] = {};
        alignas(64) float stepOverL[kPacket] = {};
    };
    LaneSegments laneSegments(const int* lanes, const int64_t* firsts, const int* counts, int nl, int span,
                              LaneArrays& arrays);
    bool corrects(const int* lanes, int nl) const;
    GreyRamp greyRamp() const;
    static GreyRamp greyRamp(const TransferFunction& tf);
    void classifyBlock(const int* lanes, int nl, int cells);
    [[gnu::always_inline]] void classifyBlock(const TransferFunction& tf, bool grey, const int* lanes, int nl, int cells);
    template <int C, Classify From, bool Modulate>
    void compositeLanes(const int* lanes, const int* counts, int nl, int span);

    // mida (eq. 2–3): render_kernel_mida.h.
    void compositeMida(RayState& st, int l, int n);
    void compositeMidaLanes(const int* lanes, const int64_t* firsts, const int* counts, int nl, int span);

    // mip, mgmp, minip, average, attenuated_mip, and the pixel: render_kernel_projection.h.
    void tfColour(float s, float rgb[3]) const;
    void projectLanes(const float* block, const int* lanes, const int* counts, int nl, int span, bool max);
    void project(RayState& st, int n);
    void finish(int r, float out[4]) const;
    const RenderSettings& mSettings;
    Sampler mSampler;
    uint32_t mInputs;
    double mMinSpacing = 1, mDiagonal = 0;
    std::vector<const Measure*> mMeasures;
    std::vector<float> mWeights;
    std::vector<MeasureState> mStates;  // [measure · kPacket + ray]
    bool mComposites = true, mShade = false, mGrey = true, mTerminate = false, mTerminateSaturated = false,
         mClipToOpaque = false, mClipToNonZero = false, mSkipEmptyEnds = false, mWalk = false, mWalkTransparentOnly = false,
         mLaneMeasures = false;
    const MacroGrid* mMacro = nullptr;
    const SkipCells* mCells = nullptr;
    std::vector<MeasureState> mTrial;    // measure states while a skip is tried
    float mMaxColour = 1;

    // Per packet.
    const RaySamples* mRays[kPacket] = {};
    RayState mRayState[kPacket];
    alignas(64) float mBlockS[Segment::kCapacity * kPacket];  // [sample · kPacket + lane]
    alignas(64) float mBlockGx[Segment::kCapacity * kPacket];
    alignas(64) float mBlockGy[Segment::kCapacity * kPacket];
    alignas(64) float mBlockGz[Segment::kCapacity * kPacket];
    alignas(64) float mBlockG[Segment::kCapacity * kPacket];
    alignas(64) float mBlockA[Segment::kCapacity * kPacket];     // α_src
    alignas(64) float mBlockC[3][Segment::kCapacity * kPacket];  // c_src (premultiplied)
    alignas(64) float mBlockBeta[Segment::kCapacity * kPacket];  // β (ibatm)
    alignas(64) float mSumBlock[Segment::kCapacity * kPacket];   // Σ w·δ (ibatm, lane path)
    alignas(64) float mBlockX[Segment::kCapacity * kPacket];     // positions (kNeedPosition)
    alignas(64) float mBlockY[Segment::kCapacity * kPacket];
    alignas(64) float mBlockZ[Segment::kCapacity * kPacket];
    DenseSampler::Lanes mLanes;  // the packet's rays as samplePacket set them up

    // Per ray segment.
    Segment mSeg;
    float mExponent = 1;
    alignas(64) float mSum[Segment::kCapacity];  // Σ w·δ
};

}  // namespace ibatm

// The kernel's parts (see the top of this file).
#include "core/render_kernel_skipping.h"
#include "core/render_kernel_sampling.h"
#include "core/render_kernel_compositing.h"
#include "core/render_kernel_mida.h"
#include "core/render_kernel_projection.h"
