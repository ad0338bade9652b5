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
        for (int r = 0; r < n; ++r) {
            mRays[r] = &rays[r];
            mRayState[r] = RayState{};
            mRayState[r].walk = Walk(rays[r]);
            if (mSettings.compositing.mode == Mode::Minip) mRayState[r].best = 2.0f;  // above any s
            RayState& st = mRayState[r];
            st.end = rays[r].count;
            // dvr changes nothing over transparent samples, mip and minip only fold in a
            // 0 over samples that are all 0: start and end in the box of the cells that matter.
            if (mClipToOpaque) mCells->clip(rays[r], SkipCells::Keep::Opaque, st.next, st.end);
            if (mClipToNonZero) {
                mCells->clip(rays[r], SkipCells::Keep::NonZero, st.next, st.end);
                if (st.next > 0 || st.end < rays[r].count)
                    st.best = mSettings.compositing.mode == Mode::Mip ? std::max(st.best, 0.0f) : std::min(st.best, 0.0f);
            }
            for (size_t m = 0; m < mMeasures.size(); ++m) state(m, r) = MeasureState{};
            if (mSkipEmptyEnds) skipLeadingEmpty(r);
        }
        int64_t evaluated = 0;
        for (;;) {
            // Each ray resumes at its own next sample, after whatever it could skip.
            int lanes[kPacket], nl = 0, span = 0;
            int64_t firsts[kPacket];
            int counts[kPacket];
            for (int r = 0; r < n; ++r) {
                RayState& st = mRayState[r];
                if (!st.done && mSkipEmptyEnds && st.next >= st.emptyFrom && st.next < st.end) skipTrailingEmpty(r);
                if (!st.done && mWalk) skipEmpty(r);
                if (st.done || st.next >= st.end) continue;
                firsts[nl] = st.next;
                counts[nl] = int(std::min<int64_t>(Segment::kCapacity, st.end - st.next));
                span = std::max(span, counts[nl]);
                lanes[nl++] = r;
            }
            if (nl == 0) break;
            samplePacket(lanes, firsts, nl, span);
            if (mInputs & kNeedGradient) gradientMagnitudes(span * kPacket);
            for (int l = 0; l < nl; ++l) {
                evaluated += counts[l];
                mRayState[lanes[l]].next += counts[l];
            }
            if (mComposites) {
                compositePacket(lanes, firsts, counts, nl, span);
            } else if (const Mode mode = mSettings.compositing.mode; mode == Mode::Mip || mode == Mode::Minip) {
                projectLanes(mBlockS, lanes, counts, nl, span, mode == Mode::Mip);
            } else if (mode == Mode::Mgmp) {
                projectLanes(mBlockG, lanes, counts, nl, span, true);
            } else {
                for (int l = 0; l < nl; ++l) {
                    loadSegment(lanes[l], l, firsts[l], counts[l]);
                    project(mRayState[lanes[l]], counts[l]);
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

    MeasureState& state(size_t m, int r) { return mStates[m * kPacket + size_t(r)]; }

    // --- empty-space skipping (MODEL.md §8) ---------------------------------------
    /// Skips, from the ray's next sample on, every macro cell whose samples the mode and
    /// each active measure can cross in closed form.
    void skipEmpty(int r)
    {
        RayState& st = mRayState[r];
        for (bool first = true; st.next < st.end; first = false) {
            float p[3];
            st.walk.at.position(st.next, p);
            // dvr and ibatm skip only transparent cells: a ray in another does not walk.
            if (first && mWalkTransparentOnly && !mCells->at(p)) return;
            // The widest cell first (wide empty space), each coarse cell tried once as the
            // ray enters it; then the fine cell, tried again after every segment.
            bool crossed = false;
            for (int level = MacroGrid::kLevels - 1; level >= 0 && !crossed; --level) {
                if (level > 0 && st.next <= st.failedTo[level]) continue;
                int64_t cell[3];
                const int64_t last = lastInCell(st.walk, st.next, p, level, cell);
                const SkipCells::Cell& c = mCells->cell(level, cell[0], cell[1], cell[2]);
                crossed = tryCross(r, c, last);
                if (!crossed) st.failedTo[level] = last;
            }
            if (!crossed) return;
        }
    }

    // ibatm with measures: outside the box of the cells that are not empty every sample
    // has s = 0, g = 0 and opacity 0, so a ray's samples before the box, and after it,
    // are crossed at once where every measure can cross them, instead of cell by cell
    // (on the chest CT the walk takes a fifth of the render).
    void skipLeadingEmpty(int r)
    {
        RayState& st = mRayState[r];
        int64_t first = 0;
        mCells->clip(*mRays[r], SkipCells::Keep::NotEmpty, first, st.emptyFrom);
        if (first > 0 && cross(r, emptySpan(0, first, true), true)) st.next = first;
    }
    void skipTrailingEmpty(int r)
    {
        RayState& st = mRayState[r];
        if (cross(r, emptySpan(st.next, st.end - st.next, st.alpha == 0.0f), true)) st.next = st.end;
    }
    static SkipSpan emptySpan(int64_t first, int64_t count, bool alphaZero)
    {
        SkipSpan span;
        span.first = first;
        span.count = count;
        span.sMin = span.sMax = span.gMax = 0.0f;
        span.alphaZero = alphaZero;
        return span;
    }

    /// Crosses samples next … last of ray r (all in the cell) in closed form when its
    /// mode and measures can.
    bool tryCross(int r, const SkipCells::Cell& cell, int64_t last)
    {
        RayState& st = mRayState[r];
        SkipSpan span;
        span.first = st.next;
        span.count = last - st.next + 1;
        span.sMin = cell.range.sMin, span.sMax = cell.range.sMax, span.gMax = cell.range.gMax;
        span.alphaZero = st.alpha == 0.0f;
        if (!cross(r, span, cell.transparent)) return false;
        st.next = last + 1;
        return true;
    }

    /// The macro cell (at a level) of sample k, at position p, and the last sample of the
    /// ray in it. In float: a sample that a rounding puts in the next cell, or a last
    /// sample a rounding past the cell's face, is harmless, as the cells' ranges include
    /// a one-voxel apron (the rounding is ~1e-7 of the distance, ~3e-5 voxel at 256).
    int64_t lastInCell(const Walk& w, int64_t k, const float p[3], int level, int64_t cell[3]) const
    {
        const float size = float(MacroGrid::cellSize(level)), perCell = 1.0f / size;  // powers of 2: exact
        const auto& n = mCells->counts(level);
        float exit = std::numeric_limits<float>::infinity();
        for (int a = 0; a < 3; ++a) {
            cell[a] = std::clamp<int64_t>(int64_t(std::floor(p[a] * perCell)), 0, n[a] - 1);
            if (w.at.step[a] == 0.0f) continue;
            const float face = float(w.at.step[a] > 0.0f ? cell[a] + 1 : cell[a]) * size;
            exit = std::min(exit, (face - w.at.base[a]) * w.perStep[a]);
        }
        if (exit >= float(w.lastSample)) return w.lastSample;
        if (!(exit > float(k))) return k;  // behind the sample (a rounding), or NaN from a tiny step
        return std::max(int64_t(std::floor(exit)), k);
    }

    /// Advances ray r's state over the span if that is exact in its mode.
    /// @param transparent  every sample of the span has opacity 0.
    bool cross(int r, const SkipSpan& span, bool transparent)
    {
        RayState& st = mRayState[r];
        const bool constant = span.sMin == span.sMax;
        switch (mSettings.compositing.mode) {
        case Mode::Dvr: return transparent;
        case Mode::Ibatm: {
            if (!transparent) return false;
            for (size_t m = 0; m < mMeasures.size(); ++m) {
                mTrial[m] = state(m, r);
                if (!mMeasures[m]->skip(span, mTrial[m])) return false;
            }
            for (size_t m = 0; m < mMeasures.size(); ++m) state(m, r) = mTrial[m];
            return true;
        }
        case Mode::Mip:
            if (span.sMax <= st.best) return true;
            if (!constant) return false;
            st.best = span.sMax;
            return true;
        case Mode::Minip:
            if (span.sMin >= st.best) return true;
            if (!constant) return false;
            st.best = span.sMin;
            return true;
        case Mode::Mgmp: return span.gMax <= st.gMax;
        case Mode::Average: {
            if (!constant) return false;
            // n equal floats summed one by one in double are exactly n times the float.
            float rgb[3];
            tfColour(span.sMin, rgb);
            for (int k = 0; k < 3; ++k) st.sum[k] += double(span.count) * double(rgb[k]);
            return true;
        }
        default: return false;  // mida, attenuated_mip: every sample counts
        }
    }

    /// Early termination is exact for ray r once no measure can produce a δ again: the
    /// voxel maxima over the cells the rest of the ray crosses bound its samples (up to
    /// one float rounding of the interpolation, MODEL.md §8).
    bool saturated(int r)
    {
        RayState& st = mRayState[r];
        if (st.sUpper < 0.0f) {
            // Walked once per ray: later samples are a subset, so these bounds stay valid.
            st.sUpper = st.gUpper = 0.0f;
            for (int64_t k = st.next; k <= st.walk.lastSample;) {
                int64_t cell[3];
                float p[3];
                st.walk.at.position(k, p);
                // 32-voxel cells: looser bounds than fine ones, but a sixty-fourth of the
                // cells to look up, which measured faster on CT (results/bench).
                const int64_t last = lastInCell(st.walk, k, p, 2, cell);
                const MacroGrid::Range& range = mMacro->range(2, cell[0], cell[1], cell[2]);
                st.sUpper = std::max(st.sUpper, range.sMax);
                st.gUpper = std::max(st.gUpper, std::min(range.gMax, 1.0f));  // g is clamped to 1
                k = last + 1;
            }
        }
        for (size_t m = 0; m < mMeasures.size(); ++m)
            if (!mMeasures[m]->saturated(state(m, r), st.sUpper, st.gUpper)) return false;
        return true;
    }

    // --- sampling ------------------------------------------------------------------
    /// The segments [firsts[l], firsts[l] + span) of the rays in lanes[0..nl), into mBlock*.
    void samplePacket(const int* lanes, const int64_t* firsts, int nl, int span)
    {
        DenseSampler::Lanes& l = mLanes;
        l.count = nl;
        for (int k = 0; k < nl; ++k) {
            const RaySamples::FloatSteps f = mRays[lanes[k]]->floatSteps();
            l.bx[k] = f.base[0], l.by[k] = f.base[1], l.bz[k] = f.base[2];
            l.dx[k] = f.step[0], l.dy[k] = f.step[1], l.dz[k] = f.step[2];
            l.k[k] = int32_t(firsts[k]);
        }
        for (int k = nl; k < kPacket; ++k) {  // idle lanes repeat lane 0
            l.bx[k] = l.bx[0], l.by[k] = l.by[0], l.bz[k] = l.bz[0];
            l.dx[k] = l.dx[0], l.dy[k] = l.dy[0], l.dz[k] = l.dz[0];
            l.k[k] = l.k[0];
        }
        const bool needG = mInputs & kNeedGradient;
        if constexpr (std::is_same_v<Sampler, DenseSampler>) {
            if (mSampler.supportsLanes()) {
                if (needG)
                    mSampler.valuesAndGradientsAcross(l, span, mBlockS, mBlockGx, mBlockGy, mBlockGz);
                else
                    mSampler.valuesAcross(l, span, mBlockS);
                return;
            }
        }
        for (int k = 0; k < nl; ++k) {
            for (int i = 0; i < span; ++i) {
                const auto p = mRays[lanes[k]]->floatPosition(firsts[k] + i);
                const int b = i * kPacket + k;
                if constexpr (std::is_same_v<Sampler, DenseSampler>) {
                    const float step[3] = {0, 0, 0};
                    if (needG)
                        mSampler.valuesAndGradients(p.data(), step, 1, &mBlockS[b], &mBlockGx[b], &mBlockGy[b],
                                                    &mBlockGz[b]);
                    else
                        mSampler.values(p.data(), step, 1, &mBlockS[b]);
                } else {
                    mBlockS[b] = mSampler.value(p[0], p[1], p[2]);
                    if (needG) {
                        float gv[3];
                        mSampler.gradient(p[0], p[1], p[2], gv);
                        mBlockGx[b] = gv[0], mBlockGy[b] = gv[1], mBlockGz[b] = gv[2];
                    }
                }
            }
        }
    }

    /// The box-local position of every cell of the block (RaySamples::floatPosition, from
    /// the lanes samplePacket set up), for the measures that read positions.
    void lanePositions(int span)
    {
        const DenseSampler::Lanes& l = mLanes;
        for (int i = 0; i < span; ++i) {
            const int row = i * kPacket;
#pragma omp simd
            for (int r = 0; r < kPacket; ++r) {
                const float u = float(l.k[r] + i);
                mBlockX[row + r] = l.bx[r] + u * l.dx[r];
                mBlockY[row + r] = l.by[r] + u * l.dy[r];
                mBlockZ[row + r] = l.bz[r] + u * l.dz[r];
            }
        }
    }

    /// g = min(1, |∇s/G|) of every sample of the block (SPEC §2).
    void gradientMagnitudes(int cells)
    {
#pragma omp simd
        for (int b = 0; b < cells; ++b)
            mBlockG[b] = std::min(1.0f, std::sqrt(mBlockGx[b] * mBlockGx[b] + mBlockGy[b] * mBlockGy[b] +
                                                  mBlockGz[b] * mBlockGz[b]));
    }

    /// Copies lane l's column of the block into the ray's segment arrays.
    void loadSegment(int r, int l, int64_t first, int n)
    {
        const RaySamples& ray = *mRays[r];
        mSeg.first = first;
        mSeg.count = n;
        mSeg.stepOverL = stepOverL(r);
        mExponent = float(ray.stepWorld / mMinSpacing);
        for (int i = 0; i < n; ++i) mSeg.s[i] = mBlockS[i * kPacket + l];
        if (mInputs & kNeedGradient)
            for (int i = 0; i < n; ++i) mSeg.g[i] = mBlockG[i * kPacket + l];
        if (mInputs & kNeedPosition) {
            for (int i = 0; i < n; ++i) {
                const auto p = ray.floatPosition(first + i);
                mSeg.x[i] = p[0], mSeg.y[i] = p[1], mSeg.z[i] = p[2];
            }
        }
        if (mInputs & kNeedDepth) {
            for (int i = 0; i < n; ++i) mSeg.d[i] = float(double(first + i) + ray.offset) * mSeg.stepOverL;
        }
    }

    // --- dvr, ibatm, mida: classification and compositing ---------------------------
    void compositePacket(const int* lanes, const int64_t* firsts, const int* counts, int nl, int span)
    {
        const int cells = span * kPacket;
        // The grey ramp without shading or opacity correction is classified inside the
        // compositing loop (no pass over the block); everything else beforehand.
        const bool fused = mGrey && !mShade && !corrects(lanes, nl) && mSettings.compositing.mode != Mode::Mida;
        if (!fused) classifyBlock(lanes, nl, cells);
        if (mSettings.compositing.mode == Mode::Mida) {
            const auto& comp = mSettings.compositing;
            if (comp.gamma <= 0.0 || comp.midaBlend == MidaBlend::Post) {
                compositeMidaLanes(lanes, firsts, counts, nl, span);
                return;
            }
            for (int l = 0; l < nl; ++l) {
                loadSegment(lanes[l], l, firsts[l], counts[l]);
                compositeMida(mRayState[lanes[l]], l, counts[l]);
            }
            return;
        }
        const bool modulate = mSettings.compositing.mode == Mode::Ibatm && !mMeasures.empty();
        if (modulate && mLaneMeasures) {
            modulateLanes(lanes, firsts, counts, nl, span);
        } else if (modulate) {
            // Each ray's measures see its own segment; β goes back into the block.
            for (int l = 0; l < nl; ++l) {
                const int r = lanes[l];
                loadSegment(r, l, firsts[l], counts[l]);
                std::fill(mSum, mSum + counts[l], 0.0f);
                for (size_t m = 0; m < mMeasures.size(); ++m)
                    mMeasures[m]->accumulate(mSeg, mWeights[m], state(m, r), mSum);
                for (int i = 0; i < counts[l]; ++i)
                    mBlockBeta[i * kPacket + l] = 1.0f - std::min(std::max(mSum[i], 0.0f), 1.0f);  // eq. 10
            }
        }
        // Branches on g stay outside the loop: a masked-off load of a block never written
        // can cost a microcode assist per sample.
        if (modulate)
            compositeWith<true>(lanes, counts, nl, span, fused);
        else
            compositeWith<false>(lanes, counts, nl, span, fused);
    }

    template <bool Modulate>
    void compositeWith(const int* lanes, const int* counts, int nl, int span, bool fused)
    {
        if (fused && (mInputs & kNeedGradient))
            compositeLanes<1, Classify::GreyWithG, Modulate>(lanes, counts, nl, span);
        else if (fused)
            compositeLanes<1, Classify::Grey, Modulate>(lanes, counts, nl, span);
        else if (mGrey)
            compositeLanes<1, Classify::Block, Modulate>(lanes, counts, nl, span);
        else
            compositeLanes<3, Classify::Block, Modulate>(lanes, counts, nl, span);
    }

    /// β for the whole packet (eq. 10) when every measure has a lane path: each adds w·δ
    /// for all lanes at once, in canonical order, so the sums are the per-ray ones.
    void modulateLanes(const int* lanes, const int64_t* firsts, const int* counts, int nl, int span)
    {
        alignas(64) int64_t first[kPacket] = {};
        alignas(64) int count[kPacket] = {};
        alignas(64) float stepOverL[kPacket] = {};
        for (int l = 0; l < nl; ++l) {
            first[l] = firsts[l], count[l] = counts[l];
            stepOverL[l] = this->stepOverL(lanes[l]);
        }
        LaneSegments seg;
        seg.stepOverL = stepOverL;
        seg.lanes = nl, seg.span = span;
        seg.s = mBlockS;
        seg.g = (mInputs & kNeedGradient) ? mBlockG : nullptr;
        seg.first = first, seg.count = count;
        if (mInputs & kNeedPosition) {
            lanePositions(span);
            seg.x = mBlockX, seg.y = mBlockY, seg.z = mBlockZ;
        }
        const int cells = span * kPacket;
        std::fill(mSumBlock, mSumBlock + cells, 0.0f);
        MeasureState* st[kPacket];
        for (size_t m = 0; m < mMeasures.size(); ++m) {
            for (int l = 0; l < nl; ++l) st[l] = &state(m, lanes[l]);
            mMeasures[m]->accumulateLanes(seg, mWeights[m], st, mSumBlock);
        }
#pragma omp simd
        for (int b = 0; b < cells; ++b) {
            float sum = mSumBlock[b];
            sum = sum < 0.0f ? 0.0f : sum;
            sum = 1.0f < sum ? 1.0f : sum;
            mBlockBeta[b] = 1.0f - sum;  // eq. 10, as std::min(std::max(sum, 0), 1)
        }
    }

    /// Whether any lane's step differs from Δ0, so opacities need correcting (SPEC §3).
    bool corrects(const int* lanes, int nl) const
    {
        for (int l = 0; l < nl; ++l)
            if (exponentOf(lanes[l]) != 1.0f) return true;
        return false;
    }
    float exponentOf(int r) const { return float(mRays[r]->stepWorld / mMinSpacing); }
    /// Δ / L of ray r: the depth measure's increment per sample.
    float stepOverL(int r) const { return mDiagonal > 0 ? float(mRays[r]->stepWorld / mDiagonal) : 0.0f; }

    /// The grey ramp's opacity of a sample (SPEC §3), written so that it vectorises:
    /// the thresholds (TransferFunction::thresholdWindow), then clamp(s · scale, 0, 1)
    /// as std::clamp rounds it.
    struct GreyRamp {
        float scale, ilo, ihi, glo, ghi;
        float opacity(float s, float g) const
        {
            const bool pass = (s >= ilo) & (s <= ihi) & (g >= glo) & (g <= ghi);
            float a = s * scale;
            a = a < 0.0f ? 0.0f : a;
            a = 1.0f < a ? 1.0f : a;
            return pass ? a : 0.0f;
        }
    };
    GreyRamp greyRamp() const { return greyRamp(mSettings.transfer); }
    static GreyRamp greyRamp(const TransferFunction& tf)
    {
        const TransferFunction::Window w = tf.thresholdWindow();
        return {float(tf.opacityScale), float(w.sLo), float(w.sHi), float(w.gLo), float(w.gHi)};
    }

    /// Corrected opacity and premultiplied colour of every sample of the block (only
    /// channel 0 when the transfer function is the grey ramp: shading keeps grey grey,
    /// so one channel is composited and copied to the others at the end).
    void classifyBlock(const int* lanes, int nl, int cells) { classifyBlock(mSettings.transfer, mGrey, lanes, nl, cells); }
    /// The same with another transfer function (the batch kernel's members' own);
    /// grey = tf.isRamp().
    [[gnu::always_inline]] void classifyBlock(const TransferFunction& tf, bool grey, const int* lanes, int nl, int cells)
    {
        const bool needG = mInputs & kNeedGradient;
        if (grey) {
            const GreyRamp ramp = greyRamp(tf);
            if (needG) {
#pragma omp simd
                for (int b = 0; b < cells; ++b) mBlockA[b] = ramp.opacity(mBlockS[b], mBlockG[b]);
            } else {
#pragma omp simd
                for (int b = 0; b < cells; ++b) mBlockA[b] = ramp.opacity(mBlockS[b], 0.0f);
            }
            std::copy(mBlockS, mBlockS + cells, mBlockC[0]);
        } else {
            for (int b = 0; b < cells; ++b) {
                const float s = mBlockS[b];
                float rgb[3], a;
                tf.classify(s, rgb, a);
                if (!tf.passesThresholds(s, needG ? mBlockG[b] : 0.0f)) a = 0.0f;
                mBlockA[b] = a;
                mBlockC[0][b] = rgb[0], mBlockC[1][b] = rgb[1], mBlockC[2][b] = rgb[2];
            }
        }
        // Opacity correction (Δ/Δ0 ≠ 1) and shading, a row of lanes at a time (lane_shading.h);
        // skipped when neither applies.
        LaneShading shading(mSettings.shading, mShade);
        for (int l = 0; l < nl; ++l) shading.setLane(l, exponentOf(lanes[l]), mRays[lanes[l]]->dirWorld);
        shading.finish(nl);
        if (shading.correct || shading.shade) {
            for (int b = 0; b < cells; b += kPacket) {
                float* c[3] = {mBlockC[0] + b, mBlockC[1] + b, mBlockC[2] + b};
                if (grey)
                    shading.row<1>(mBlockA + b, c, mBlockGx + b, mBlockGy + b, mBlockGz + b);
                else
                    shading.row<3>(mBlockA + b, c, mBlockGx + b, mBlockGy + b, mBlockGz + b);
            }
        }
        for (int k = 0; k < (grey ? 1 : 3); ++k) {
#pragma omp simd
            for (int b = 0; b < cells; ++b) mBlockC[k][b] *= mBlockA[b];
        }
    }

    /// Where compositeLanes takes α_src and c_src: the classified block, or the grey ramp
    /// applied to s (and g) in the loop itself.
    enum class Classify { Block, Grey, GreyWithG };

    /// dvr and ibatm (eq. 4) for the packet's rays in lock-step, C colour channels.
    template <int C, Classify From, bool Modulate>
    void compositeLanes(const int* lanes, const int* counts, int nl, int span)
    {
        alignas(64) float c[3][kPacket], alpha[kPacket];
        alignas(64) int count[kPacket];
        for (int l = 0; l < kPacket; ++l) {
            const RayState& st = mRayState[lanes[l < nl ? l : 0]];
            for (int k = 0; k < C; ++k) c[k][l] = st.c[k];
            alpha[l] = st.alpha;
            count[l] = l < nl ? counts[l] : 0;
        }
        const GreyRamp ramp = greyRamp();
        for (int i = 0; i < span; ++i) {
            const int row = i * kPacket;
#pragma omp simd
            for (int l = 0; l < kPacket; ++l) {
                // A row past the lane's segment composites nothing, exactly: β = 1 and a
                // source of 0 leave α and c as they are (select_bits.h: no conditional
                // stores, so the loop vectorises on AVX2 too).
                const int32_t on = laneMask(i < count[l]);
                const float a = Modulate ? alpha[l] * selectBits(on, mBlockBeta[row + l], 1.0f) : alpha[l];
                const float t = 1.0f - a;
                float aSrc, cSrc[C];
                if constexpr (From != Classify::Block) {
                    const float s = mBlockS[row + l];
                    const float opacity = ramp.opacity(s, From == Classify::GreyWithG ? mBlockG[row + l] : 0.0f);
                    aSrc = selectBits(on, opacity, 0.0f);
                    cSrc[0] = selectBits(on, s * opacity, 0.0f);
                } else {
                    aSrc = selectBits(on, mBlockA[row + l], 0.0f);
                    for (int k = 0; k < C; ++k) cSrc[k] = selectBits(on, mBlockC[k][row + l], 0.0f);
                }
                for (int k = 0; k < C; ++k) c[k][l] = c[k][l] + t * cSrc[k];
                alpha[l] = a + t * aSrc;
            }
        }
        for (int l = 0; l < nl; ++l) {
            RayState& st = mRayState[lanes[l]];
            for (int k = 0; k < C; ++k) st.c[k] = c[k][l];
            st.alpha = alpha[l];
            if ((1.0f - alpha[l]) * mMaxColour <= kTerminationTolerance &&
                (mTerminate || (mTerminateSaturated && saturated(lanes[l]))))
                st.done = true;
        }
    }

    /// The unshaded, unpremultiplied TF colour at s (the projection modes' colour).
    void tfColour(float s, float rgb[3]) const
    {
        float a;
        mSettings.transfer.classify(s, rgb, a);
    }

    // --- mida: eq. 2–3 -----------------------------------------------------------------
    /// β from max_intensity's δ scaled by (1 + γ) also scales the colour; γ > 0 blends
    /// with MIP after the loop (finish) or, Voreen's way, inside it.
    void compositeMida(RayState& st, int l, int n)
    {
        const auto& comp = mSettings.compositing;
        const float gamma = float(comp.gamma);
        const bool blend = gamma > 0.0f;
        const bool inLoop = blend && comp.midaBlend == MidaBlend::InLoop;
        const float midaScale = 1.0f + std::min(gamma, 0.0f);
        float* c = st.c;
        for (int i = 0; i < n; ++i) {
            const float s = mSeg.s[i];
            const int b = i * kPacket + l;
            const float cSrc[3] = {mBlockC[0][b], mBlockC[mGrey ? 0 : 1][b], mBlockC[mGrey ? 0 : 2][b]};
            const float aSrc = mBlockA[b];
            float delta = 0.0f;
            if (mSeg.first + i == 0) {
                st.runMax = s;
            } else {
                delta = std::max(0.0f, s - st.runMax);
                st.runMax = std::max(st.runMax, s);
            }
            const float beta = 1.0f - delta * midaScale;  // in [0, 1]
            if (blend) {
                const bool newMax = s > st.mipS;
                if (newMax) {
                    st.mipS = s;
                    tfColour(s, st.mipRgb);
                }
                if (inLoop) {
                    // Voreen's compositeMIDA: blend the MIP and MIDA steps of the
                    // running result at every sample.
                    float mc[3] = {c[0], c[1], c[2]}, ma = st.alpha;
                    if (newMax) {
                        mc[0] = st.mipRgb[0], mc[1] = st.mipRgb[1], mc[2] = st.mipRgb[2];
                        ma = 1.0f;
                    }
                    const float aMod = beta * st.alpha;
                    for (int k = 0; k < 3; ++k) {
                        const float midaC = beta * c[k] + (1.0f - aMod) * cSrc[k];
                        c[k] = gamma * mc[k] + (1.0f - gamma) * midaC;
                    }
                    st.alpha = gamma * ma + (1.0f - gamma) * (aMod + (1.0f - aMod) * aSrc);
                    continue;
                }
            }
            for (int k = 0; k < 3; ++k) c[k] *= beta;
            st.alpha *= beta;
            const float t = 1.0f - st.alpha;
            for (int k = 0; k < 3; ++k) c[k] += t * cSrc[k];
            st.alpha += t * aSrc;
        }
    }

    /// mida for the packet's rays in lock-step, where no blend runs inside the loop
    /// (γ ≤ 0, or γ > 0 blended with MIP at the end): compositeMida's operations, lane
    /// by lane, with rows past a lane's segment leaving its state as it is.
    void compositeMidaLanes(const int* lanes, const int64_t* firsts, const int* counts, int nl, int span)
    {
        const float midaScale = 1.0f + std::min(float(mSettings.compositing.gamma), 0.0f);
        const bool blendsMip = mSettings.compositing.gamma > 0.0;
        alignas(64) float c[3][kPacket], alpha[kPacket], runMax[kPacket], mipS[kPacket];
        alignas(64) int32_t count[kPacket], start[kPacket];
        for (int l = 0; l < kPacket; ++l) {
            const RayState& st = mRayState[lanes[l < nl ? l : 0]];
            for (int k = 0; k < 3; ++k) c[k][l] = st.c[k];
            alpha[l] = st.alpha, runMax[l] = st.runMax, mipS[l] = st.mipS;
            count[l] = l < nl ? counts[l] : 0;
            start[l] = l < nl && firsts[l] == 0 ? 0 : -1;
        }
        const float* colour[3] = {mBlockC[0], mBlockC[mGrey ? 0 : 1], mBlockC[mGrey ? 0 : 2]};
        for (int i = 0; i < span; ++i) {
            const int row = i * kPacket;
#pragma omp simd
            for (int l = 0; l < kPacket; ++l) {
                const int32_t on = laneMask(i < count[l]);
                const float s = mBlockS[row + l];
                const MaxStep step = runningMaxStep(s, runMax[l], laneMask(i == start[l]));  // max_intensity's δ
                runMax[l] = selectBits(on, step.runMax, runMax[l]);
                mipS[l] = selectBits(on, s > mipS[l] ? s : mipS[l], mipS[l]);
                const float beta = 1.0f - step.delta * midaScale;  // in [0, 1]
                const float a = alpha[l] * beta;
                const float t = 1.0f - a;
                for (int k = 0; k < 3; ++k) c[k][l] = selectBits(on, c[k][l] * beta + t * colour[k][row + l], c[k][l]);
                alpha[l] = selectBits(on, a + t * mBlockA[row + l], alpha[l]);
            }
        }
        for (int l = 0; l < nl; ++l) {
            RayState& st = mRayState[lanes[l]];
            for (int k = 0; k < 3; ++k) st.c[k] = c[k][l];
            st.alpha = alpha[l], st.runMax = runMax[l];
            if (blendsMip && mipS[l] != st.mipS) {  // the MIP half's colour (finish())
                st.mipS = mipS[l];
                tfColour(st.mipS, st.mipRgb);
            }
        }
    }

    // --- mip, mgmp, minip (in lock-step), average, attenuated_mip (per ray) -----------
    /// mip and minip (block = s) and mgmp (block = g) for the packet in lock-step: the
    /// running maximum (or minimum) of each lane's column.
    void projectLanes(const float* block, const int* lanes, const int* counts, int nl, int span, bool max)
    {
        alignas(64) float best[kPacket];
        alignas(64) int count[kPacket];
        const bool g = block == mBlockG;
        for (int l = 0; l < kPacket; ++l) {
            const RayState& st = mRayState[lanes[l < nl ? l : 0]];
            best[l] = g ? st.gMax : st.best;
            count[l] = l < nl ? counts[l] : 0;
        }
        for (int i = 0; i < span; ++i) {
            const float* row = block + i * kPacket;
            if (max) {
#pragma omp simd
                for (int l = 0; l < kPacket; ++l) best[l] = i < count[l] && row[l] > best[l] ? row[l] : best[l];
            } else {
#pragma omp simd
                for (int l = 0; l < kPacket; ++l) best[l] = i < count[l] && row[l] < best[l] ? row[l] : best[l];
            }
        }
        for (int l = 0; l < nl; ++l) (g ? mRayState[lanes[l]].gMax : mRayState[lanes[l]].best) = best[l];
    }


    /// average and attenuated_mip, one ray's segment.
    void project(RayState& st, int n)
    {
        const Mode mode = mSettings.compositing.mode;
        switch (mode) {
        case Mode::Average:
            for (int i = 0; i < n; ++i) {
                float rgb[3];
                tfColour(mSeg.s[i], rgb);
                for (int k = 0; k < 3; ++k) st.sum[k] += rgb[k];
            }
            break;
        case Mode::AttenuatedMip: {
            const float attenuation = float(mSettings.compositing.attenuation);
            for (int i = 0; i < n; ++i) {
                const float s = mSeg.s[i];
                const float scaled = s * float(std::exp(-attenuation * st.attenuationSum));
                st.best = scaled > st.best ? scaled : st.best;
                st.attenuationSum += double(mExponent) * double(s);  // Δ in voxels of Δ0
            }
            break;
        }
        default: break;
        }
    }

    // --- the pixel -------------------------------------------------------------------
    void finish(int r, float out[4]) const
    {
        const RayState& st = mRayState[r];
        out[0] = out[1] = out[2] = out[3] = 0.0f;
        const int64_t count = mRays[r]->count;
        if (count <= 0) return;
        const Mode mode = mSettings.compositing.mode;
        float rgb[3] = {st.c[0], st.c[1], st.c[2]}, alpha = st.alpha;
        switch (mode) {
        case Mode::Dvr:
        case Mode::Ibatm:
            if (mGrey) rgb[1] = rgb[2] = rgb[0];
            break;
        case Mode::Mida: {
            const float gamma = float(mSettings.compositing.gamma);
            if (gamma > 0.0f && mSettings.compositing.midaBlend == MidaBlend::Post) {
                // Bruckner & Gröller: (1 − γ)·MIDA(γ = 0) + γ·MIP, colour and alpha.
                for (int k = 0; k < 3; ++k) rgb[k] = (1.0f - gamma) * rgb[k] + gamma * st.mipRgb[k];
                alpha = (1.0f - gamma) * alpha + gamma;
            }
            break;
        }
        case Mode::Mgmp:
            rgb[0] = rgb[1] = rgb[2] = st.gMax;
            alpha = 1.0f;
            break;
        case Mode::Average:
            for (int k = 0; k < 3; ++k) rgb[k] = float(st.sum[k] / double(count));
            alpha = 1.0f;
            break;
        default:  // mip, minip, attenuated_mip: the TF colour at the winning value
            tfColour(st.best, rgb);
            alpha = 1.0f;
            break;
        }
        out[0] = rgb[0], out[1] = rgb[1], out[2] = rgb[2], out[3] = alpha;
    }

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
