/// @file batch_kernel.h
/// @brief One walk of a packet of rays, composited for many renders at once.
///
/// Renders that differ only in how samples are classified and composited (their
/// weights; for mida, γ; their transfer functions) take the same samples, and every
/// measure's δ depends on the samples alone. So BatchKernel walks a packet once with
/// RayKernel's own walk and sampling (one kernel for the whole batch, holding the union
/// of the batch's measures), computes each measure's δ once per sample (RayKernel's lane
/// or segment path with w = 1, so the block holds δ itself), classifies once per
/// transfer function (RayKernel::classifyBlock), and then runs, per render, the compositing
/// loop of eq. 4 and 10 with that render's β: Σ w·δ over its own measures, in its
/// canonical order, which gives the separate render's sums bit for bit (w·δ is what
/// every measure adds, Measure::accumulate).
///
/// Skipping stays exact for every render: a span is crossed only where it is transparent
/// under every transfer function, every measure of the union accepts it (then each
/// render's own subset does) and, where a measure
/// needs α_dst = 0, only while every render's α_dst is 0. Early termination is per
/// render and ray (each render's own rule, RayKernel::compositeLanes); a ray's walk
/// ends when every render has terminated it.
///
/// recordPacket walks the same way for one member but keeps, instead of compositing,
/// each ray's runs of β = 1 (weight_cache.h).
#pragma once

#include "core/render_kernel.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace ibatm {

/// One render of a batch, as the shared walk composites it.
struct BatchMember {
    int transfer = 0;           ///< its transfer function, an index into the kernel's
    float maxColour = 1;        ///< the bound on its source colours (early termination)
    bool mida = false;          ///< mida; else dvr or ibatm
    std::vector<int> terms;     ///< ibatm: its measures, as indices into the walk's, in its canonical order
    std::vector<float> weights; ///< per term, as RayKernel rounds them
    float midaScale = 1;        ///< mida: 1 + min(γ, 0)
    float gamma = 0;            ///< mida: γ > 0 blends with MIP after the loop
    bool terminate = false;          ///< early termination without measures (dvr, ibatm without)
    bool terminateSaturated = false; ///< early termination once every one of its measures saturates
};

template <class Sampler>
class BatchKernel {
    using Walker = RayKernel<Sampler>;

public:
    static constexpr int kPacket = Walker::kPacket;
    static constexpr int kCells = Segment::kCapacity * kPacket;

    /// @param walk     the batch's shared settings: camera, sampling, classification,
    ///                 the mode whose skipping the walk may do, and the union of the
    ///                 members' measures (bound, in canonical order).
    /// @param inputs   what the samples must carry for every member.
    /// @param members    sorted so that members with equal transfer functions, and among
    ///                   them equal terms, are neighbours.
    /// @param transfers  the members' transfer functions (cells: transparent under all).
    BatchKernel(const RenderSettings& walk, uint32_t inputs, const std::vector<BatchMember>& members,
                const std::vector<TransferFunction>& transfers, const Sampler& sampler, const VolumeGeometry& geom,
                const MacroGrid* macro, const SkipCells* cells)
        : mWalk(walk, sampler, geom, macro, cells), mMembers(members), mTransfers(transfers)
    {
        mWalk.mInputs = inputs;
        const size_t k = members.size(), m = mWalk.mMeasures.size();
        mDeltaStore.reset(new float[m * kCells + 16]);
        mDeltas = alignTo64(mDeltaStore.get());
        mC.assign(k * 3 * kPacket, 0.0f);
        mAlpha.assign(k * kPacket, 0.0f);
        mDone.assign(k, 0);
        mRows.assign(m, 0);
        mOpen.assign(m * kPacket, 0.0f);
        for (const BatchMember& b : members) mAnyMida |= b.mida;
        for (size_t b = 0, e; b < k; b = e) {  // runs of one classification and loop shape
            for (e = b + 1; e < k && members[e].transfer == members[b].transfer && members[e].mida == members[b].mida &&
                            members[e].terms == members[b].terms;
                 ++e) {}
            mRuns.push_back({int(b), int(e)});
        }
        mActive.resize(k);
    }

    /// Renders rays[0..n) (n ≤ kPacket) for every member: member j's pixel of ray r is
    /// images[j][pixel[r] .. + 4) (RGBA). Returns the samples evaluated by the walk.
    int64_t renderPacket(const RaySamples* rays, int n, const size_t* pixel, float* const* images)
    {
        return walkPacket(rays, n, [&](int r) { finish(r, pixel[r], images); });
    }

    /// The recorder's walk (weight_cache.h): one member, whose terms are every measure
    /// of the walk. Instead of compositing, ray r's samples are cut into runs, each
    /// starting at a sample where some δ ≠ 0, and each run is kept as {its first sample's
    /// δ per measure, its colour (1 channel for a ramp, else 3) and α composited from 0
    /// with β = 1}; the run before the first such sample has δ = 0. `out` becomes the
    /// packet's runs as rows, row j holding each field of the j-th run of every ray
    /// (kPacket lanes per field); a ray with fewer runs has zeros there, a run that
    /// changes nothing. Returns the samples evaluated.
    int64_t recordPacket(const RaySamples* rays, int n, std::vector<float>& out)
    {
        mRecording = true;
        mOpaque = 0;
        std::fill(mOpen.begin(), mOpen.end(), 0.0f);
        for (auto& runs : mRayRuns) runs.clear();
        const int channels = mTransfers.front().isRamp() ? 1 : 3;
        const int64_t evaluated = walkPacket(rays, n, [&](int r) {
            if (mWalk.mRays[r]->count == 0) return;
            float c[3];
            for (int k = 0; k < channels; ++k) c[k] = colour(0, k)[r];
            closeRun(r, c, channels, alpha(0)[r]);
        });
        const size_t fields = mWalk.mMeasures.size() + size_t(channels) + 1;
        size_t rows = 0;
        for (int r = 0; r < n; ++r) rows = std::max(rows, mRayRuns[size_t(r)].size() / fields);
        out.assign(rows * fields * kPacket, 0.0f);
        for (int r = 0; r < n; ++r) {
            const std::vector<float>& runs = mRayRuns[size_t(r)];
            for (size_t i = 0; i < runs.size(); ++i) out[i * kPacket + size_t(r)] = runs[i];
        }
        return evaluated;
    }

private:
    template <class Finish>
    int64_t walkPacket(const RaySamples* rays, int n, Finish finishRay)
    {
        Walker& w = mWalk;
        for (int r = 0; r < n; ++r) w.startRay(rays[r], r);
        std::fill(mC.begin(), mC.end(), 0.0f);
        std::fill(mAlpha.begin(), mAlpha.end(), 0.0f);
        const uint32_t all = n >= 32 ? ~0u : (1u << n) - 1;
        std::fill(mDone.begin(), mDone.end(), 0u);
        mAllRays = all;
        int64_t evaluated = 0;
        for (;;) {
            typename Walker::PacketSegments seg;
            for (int r = 0; r < n; ++r) {
                auto& st = w.mRayState[r];
                if (st.done) continue;
                // The walk crosses a span needing α_dst = 0 only where every member's is.
                if (w.mWalk || w.mSkipEmptyEnds) st.alpha = anyAlpha(r) ? 1.0f : 0.0f;
                w.skipAhead(r);
                seg.add(r, st);
            }
            if (seg.nl == 0) break;
            evaluated += w.sampleSegments(seg);
            computeDeltas(seg.lanes, seg.firsts, seg.counts, seg.nl, seg.span);
            if (mRecording) recordRuns(seg.lanes, seg.counts, seg.nl, seg.span);
            else compositeMembers(seg.lanes, seg.counts, seg.nl, seg.span);
            terminate(seg.lanes, seg.nl);
        }
        for (int r = 0; r < n; ++r) finishRay(r);
        return evaluated;
    }

    struct Run {
        int begin, end;  // members [begin, end) share their terms
    };

    static float* alignTo64(float* p)
    {
        return reinterpret_cast<float*>((reinterpret_cast<uintptr_t>(p) + 63) & ~uintptr_t(63));
    }
    float* delta(size_t m) { return mDeltas + m * kCells; }
    static constexpr int kMaxTerms = 64;  ///< terms of a member (renderBatch renders larger ones alone)
    float* colour(size_t j, int k) { return &mC[(j * 3 + size_t(k)) * kPacket]; }
    float* alpha(size_t j) { return &mAlpha[j * kPacket]; }

    bool anyAlpha(int r) const
    {
        if ((mOpaque >> r) & 1u) return true;  // the recorder: a closed run had α > 0
        for (size_t j = 0; j < mMembers.size(); ++j)
            if (mAlpha[j * kPacket + size_t(r)] != 0.0f) return true;
        return false;
    }

    /// Every measure's δ into its block (w = 1 adds δ itself to 0), mida's δ (the rise of
    /// s above its running max, as compositeMidaLanes takes it), and per block the rows
    /// with any δ ≠ 0.
    void computeDeltas(const int* lanes, const int64_t* firsts, const int* counts, int nl, int span)
    {
        Walker& w = mWalk;
        const int cells = span * kPacket;
        const size_t nm = w.mMeasures.size();
        for (size_t m = 0; m < nm; ++m) std::fill(delta(m), delta(m) + cells, 0.0f);
        if (nm > 0 && w.mLaneMeasures) {
            typename Walker::LaneArrays arrays;
            const LaneSegments seg = w.laneSegments(lanes, firsts, counts, nl, span, arrays);
            MeasureState* st[kPacket];
            for (size_t m = 0; m < nm; ++m) {
                for (int l = 0; l < nl; ++l) st[l] = &w.state(m, lanes[l]);
                w.mMeasures[m]->accumulateLanes(seg, 1.0f, st, delta(m));
            }
        } else if (nm > 0) {
            for (int l = 0; l < nl; ++l) {
                const int r = lanes[l];
                w.loadSegment(r, l, firsts[l], counts[l]);
                for (size_t m = 0; m < nm; ++m) {
                    std::fill(w.mSum, w.mSum + counts[l], 0.0f);
                    w.mMeasures[m]->accumulate(w.mSeg, 1.0f, w.state(m, r), w.mSum);
                    float* d = delta(m);
                    for (int i = 0; i < counts[l]; ++i) d[i * kPacket + l] = w.mSum[i];
                }
            }
        }
        for (size_t m = 0; m < nm; ++m) mRows[m] = nonZeroRows(delta(m), span);
        if (mAnyMida) midaDeltas(lanes, firsts, counts, nl, span);
    }

    void midaDeltas(const int* lanes, const int64_t* firsts, const int* counts, int nl, int span)
    {
        Walker& w = mWalk;
        alignas(64) float runMax[kPacket], mipS[kPacket];
        alignas(64) int32_t count[kPacket], start[kPacket];
        for (int l = 0; l < kPacket; ++l) {
            const auto& st = w.laneState(lanes, nl, l);
            runMax[l] = st.runMax, mipS[l] = st.mipS;
            count[l] = l < nl ? counts[l] : 0;
            start[l] = l < nl && firsts[l] == 0 ? 0 : -1;
        }
        for (int i = 0; i < span; ++i) {
            const int row = i * kPacket;
#pragma omp simd
            for (int l = 0; l < kPacket; ++l) {
                const int32_t on = laneMask(i < count[l]);
                const float s = w.mBlockS[row + l];
                const MaxStep step = runningMaxStep(s, runMax[l], laneMask(i == start[l]));
                mMidaDelta[row + l] = selectBits(on, step.delta, 0.0f);
                runMax[l] = selectBits(on, step.runMax, runMax[l]);
                mipS[l] = selectBits(on, s > mipS[l] ? s : mipS[l], mipS[l]);
            }
        }
        for (int l = 0; l < nl; ++l) {
            auto& st = w.mRayState[lanes[l]];
            st.runMax = runMax[l], st.mipS = mipS[l];
        }
        mMidaRows = nonZeroRows(mMidaDelta, span);
    }

    static uint64_t nonZeroRows(const float* block, int span)
    {
        uint64_t rows = 0;
        for (int i = 0; i < span; ++i) {
            int any = 0;
#pragma omp simd reduction(| : any)
            for (int l = 0; l < kPacket; ++l) any |= block[i * kPacket + l] != 0.0f;
            rows |= uint64_t(any) << i;
        }
        return rows;
    }

    /// Sources of 0 in the cells past each lane's segment (and in idle lanes): there β = 1
    /// (every δ is 0 there) and a source of 0 leave a member's α and c exactly as they
    /// are, so the compositing loops need no lane masks.
    void clearIdleCells(const int* counts, int nl, int span, bool grey)
    {
        Walker& w = mWalk;
        alignas(64) int32_t count[kPacket] = {};
        bool partial = nl < kPacket;
        for (int l = 0; l < nl; ++l) {
            count[l] = counts[l];
            partial |= counts[l] < span;
        }
        if (!partial) return;
        const int channels = grey ? 1 : 3;
        for (int i = 0; i < span; ++i) {
            const int row = i * kPacket;
#pragma omp simd
            for (int l = 0; l < kPacket; ++l) {
                const int32_t on = laneMask(i < count[l]);
                w.mBlockA[row + l] = selectBits(on, w.mBlockA[row + l], 0.0f);
                w.mBlockC[0][row + l] = selectBits(on, w.mBlockC[0][row + l], 0.0f);
            }
            for (int k = 1; k < channels; ++k) {
#pragma omp simd
                for (int l = 0; l < kPacket; ++l)
                    w.mBlockC[k][row + l] = selectBits(laneMask(i < count[l]), w.mBlockC[k][row + l], 0.0f);
            }
        }
    }

    // --- compositing: eq. 4 with each member's β ------------------------------------
    /// Each transfer function's classification of the block (as RayKernel's), then the
    /// runs of members that use it.
    void compositeMembers(const int* lanes, const int* counts, int nl, int span)
    {
        int classified = -1;
        for (const Run& run : mRuns) {
            int na = 0;
            for (int j = run.begin; j < run.end; ++j)
                if (mDone[size_t(j)] != mAllRays) mActive[size_t(na++)] = j;
            if (na == 0) continue;
            const BatchMember& shape = mMembers[size_t(run.begin)];
            const bool grey = mTransfers[size_t(shape.transfer)].isRamp();
            if (shape.transfer != classified) {
                mWalk.classifyBlock(mTransfers[size_t(shape.transfer)], grey, lanes, nl, span * kPacket);
                clearIdleCells(counts, nl, span, grey);
                classified = shape.transfer;
            }
            const float* d[kMaxTerms];
            uint64_t rows = 0;
            const int nt = shape.mida ? 0 : int(shape.terms.size());
            if (shape.mida) {
                d[0] = mMidaDelta;
                rows = mMidaRows;
            } else {
                for (int t = 0; t < nt; ++t) {
                    d[t] = delta(size_t(shape.terms[size_t(t)]));
                    rows |= mRows[size_t(shape.terms[size_t(t)])];
                }
            }
            for (int a = 0; a < na;) {
                const int v = na - a >= 4 ? 4 : na - a >= 2 ? 2 : 1;
                const int* group = &mActive[size_t(a)];
                if (grey) compositeShape<1>(shape.mida, nt, v, group, d, rows, lanes, nl, span);
                else compositeShape<3>(shape.mida, nt, v, group, d, rows, lanes, nl, span);
                a += v;
            }
        }
    }

    template <int C>
    void compositeShape(bool mida, int nt, int v, const int* group, const float* const* d, uint64_t rows,
                        const int* lanes, int nl, int span)
    {
        if (mida) return dispatchV<C, kMida>(v, nt, group, d, rows, lanes, nl, span);
        switch (nt) {
        case 0: return dispatchV<C, 0>(v, nt, group, d, rows, lanes, nl, span);
        case 1: return dispatchV<C, 1>(v, nt, group, d, rows, lanes, nl, span);
        case 2: return dispatchV<C, 2>(v, nt, group, d, rows, lanes, nl, span);
        default: return dispatchV<C, kAnyTerms>(v, nt, group, d, rows, lanes, nl, span);
        }
    }
    static constexpr int kMida = -1, kAnyTerms = -2;

    template <int C, int T>
    void dispatchV(int v, int nt, const int* group, const float* const* d, uint64_t rows, const int* lanes, int nl,
                   int span)
    {
        if (v == 4) compositeGroup<C, T, 4>(nt, group, d, rows, lanes, nl, span);
        else if (v == 2) compositeGroup<C, T, 2>(nt, group, d, rows, lanes, nl, span);
        else compositeGroup<C, T, 1>(nt, group, d, rows, lanes, nl, span);
    }

    /// V members with the same terms (T of them; kMida: mida's δ; kAnyTerms: nt),
    /// composited together row by row (V independent chains hide the loop's latency).
    /// Rows where no lane has a δ ≠ 0 take β = 1 for every member: the update without
    /// the product α·β, which is α there.
    template <int C, int T, int V>
    void compositeGroup(int nt, const int* group, const float* const* d, uint64_t rows, const int* lanes, int nl,
                        int span)
    {
        Walker& w = mWalk;
        alignas(64) float c[V][C][kPacket], a[V][kPacket];
        constexpr int kW = T > 0 ? T : 1;
        float weight[V][kW];
        float scale[V];
        for (int v = 0; v < V; ++v) {
            const BatchMember& b = mMembers[size_t(group[v])];
            if constexpr (T > 0)
                for (int t = 0; t < T; ++t) weight[v][t] = b.weights[size_t(t)];
            scale[v] = b.midaScale;
            for (int l = 0; l < kPacket; ++l) {
                const int r = lanes[l < nl ? l : 0];
                for (int k = 0; k < C; ++k) c[v][k][l] = colour(size_t(group[v]), k)[r];
                a[v][l] = alpha(size_t(group[v]))[r];
            }
        }
        const float* aSrc = w.mBlockA;
        const float* cSrc[3] = {w.mBlockC[0], w.mBlockC[C == 3 ? 1 : 0], w.mBlockC[C == 3 ? 2 : 0]};
        for (int i = 0; i < span; ++i) {
            const int row = i * kPacket;
            if constexpr (T != 0) {
                if ((rows >> i) & 1u) {
                    for (int v = 0; v < V; ++v) {
                        if constexpr (T == kAnyTerms) {
                            modulatedRowAny<C>(row, c[v], a[v], d, mMembers[size_t(group[v])].weights.data(), nt,
                                               aSrc, cSrc);
                        } else {
#pragma omp simd
                            for (int l = 0; l < kPacket; ++l) {
                                float beta;
                                if constexpr (T == kMida) {
                                    beta = 1.0f - d[0][row + l] * scale[v];  // in [0, 1]
                                } else {
                                    float sum = 0.0f;
                                    for (int t = 0; t < T; ++t) sum += weight[v][t] * d[t][row + l];
                                    sum = sum < 0.0f ? 0.0f : sum;
                                    sum = 1.0f < sum ? 1.0f : sum;
                                    beta = 1.0f - sum;  // eq. 10
                                }
                                const float am = a[v][l] * beta;
                                const float t = 1.0f - am;
                                for (int k = 0; k < C; ++k) {
                                    if constexpr (T == kMida)
                                        c[v][k][l] = c[v][k][l] * beta + t * cSrc[k][row + l];
                                    else
                                        c[v][k][l] = c[v][k][l] + t * cSrc[k][row + l];
                                }
                                a[v][l] = am + t * aSrc[row + l];
                            }
                        }
                    }
                    continue;
                }
            }
            for (int v = 0; v < V; ++v) {
#pragma omp simd
                for (int l = 0; l < kPacket; ++l) {
                    const float t = 1.0f - a[v][l];
                    for (int k = 0; k < C; ++k) c[v][k][l] = c[v][k][l] + t * cSrc[k][row + l];
                    a[v][l] = a[v][l] + t * aSrc[row + l];
                }
            }
        }
        for (int v = 0; v < V; ++v) {
            const uint32_t done = mDone[size_t(group[v])];
            for (int l = 0; l < nl; ++l) {
                const int r = lanes[l];
                if ((done >> r) & 1u) continue;  // terminated: its pixel is final
                for (int k = 0; k < C; ++k) colour(size_t(group[v]), k)[r] = c[v][k][l];
                alpha(size_t(group[v]))[r] = a[v][l];
            }
        }
    }

    /// One row of a member with any number of terms.
    template <int C>
    static void modulatedRowAny(int row, float (*c)[kPacket], float* a, const float* const* d, const float* weights,
                                int nt, const float* aSrc, const float* const* cSrc)
    {
        alignas(64) float sum[kPacket] = {};
        for (int t = 0; t < nt; ++t) {
            const float* dt = d[t];
            const float wt = weights[t];
#pragma omp simd
            for (int l = 0; l < kPacket; ++l) sum[l] += wt * dt[row + l];
        }
#pragma omp simd
        for (int l = 0; l < kPacket; ++l) {
            float s = sum[l];
            s = s < 0.0f ? 0.0f : s;
            s = 1.0f < s ? 1.0f : s;
            const float am = a[l] * (1.0f - s);
            const float t = 1.0f - am;
            for (int k = 0; k < C; ++k) c[k][l] = c[k][l] + t * cSrc[k][row + l];
            a[l] = am + t * aSrc[row + l];
        }
    }

    // --- recording: runs of β = 1 (recordPacket) -----------------------------------
    void recordRuns(const int* lanes, const int* counts, int nl, int span)
    {
        const bool grey = mTransfers.front().isRamp();
        mWalk.classifyBlock(mTransfers.front(), grey, lanes, nl, span * kPacket);
        clearIdleCells(counts, nl, span, grey);
        if (grey) recordRunsOf<1>(lanes, nl, span);
        else recordRunsOf<3>(lanes, nl, span);
    }

    /// The member's c and α are its open runs' (composited from 0 with β = 1): a sample
    /// with any δ ≠ 0 closes its ray's run and opens the next one with its δ.
    template <int C>
    void recordRunsOf(const int* lanes, int nl, int span)
    {
        Walker& w = mWalk;
        const size_t nm = w.mMeasures.size();
        uint64_t rows = 0;
        for (size_t m = 0; m < nm; ++m) rows |= mRows[m];
        alignas(64) float c[C][kPacket], a[kPacket];
        for (int l = 0; l < kPacket; ++l) {
            const int r = lanes[l < nl ? l : 0];
            for (int k = 0; k < C; ++k) c[k][l] = colour(0, k)[r];
            a[l] = alpha(0)[r];
        }
        const float* aSrc = w.mBlockA;
        const float* cSrc[3] = {w.mBlockC[0], w.mBlockC[C == 3 ? 1 : 0], w.mBlockC[C == 3 ? 2 : 0]};
        for (int i = 0; i < span; ++i) {
            const int row = i * kPacket;
            if ((rows >> i) & 1u) {
                alignas(64) int32_t opens[kPacket] = {};
                for (size_t m = 0; m < nm; ++m) {
                    const float* d = delta(m) + row;
#pragma omp simd
                    for (int l = 0; l < kPacket; ++l) opens[l] |= d[l] != 0.0f;
                }
                for (int l = 0; l < nl; ++l) {
                    if (!opens[l]) continue;
                    const int r = lanes[l];
                    float cl[3];
                    for (int k = 0; k < C; ++k) cl[k] = c[k][l], c[k][l] = 0.0f;
                    closeRun(r, cl, C, a[l]);
                    a[l] = 0.0f;
                    for (size_t m = 0; m < nm; ++m) mOpen[size_t(r) * nm + m] = delta(m)[row + l];
                }
            }
#pragma omp simd
            for (int l = 0; l < kPacket; ++l) {
                const float t = 1.0f - a[l];
                for (int k = 0; k < C; ++k) c[k][l] = c[k][l] + t * cSrc[k][row + l];
                a[l] = a[l] + t * aSrc[row + l];
            }
        }
        for (int l = 0; l < nl; ++l) {
            const int r = lanes[l];
            if ((mDone[0] >> r) & 1u) continue;
            for (int k = 0; k < C; ++k) colour(0, k)[r] = c[k][l];
            alpha(0)[r] = a[l];
        }
    }

    /// Appends ray r's open run {δ…, c…, α} to its events; the run before any δ ≠ 0 only
    /// if it holds something.
    void closeRun(int r, const float* c, int channels, float a)
    {
        const size_t nm = mWalk.mMeasures.size();
        const float* open = &mOpen[size_t(r) * nm];
        bool any = a != 0.0f;
        for (size_t m = 0; m < nm; ++m) any |= open[m] != 0.0f;
        for (int k = 0; k < channels; ++k) any |= c[k] != 0.0f;
        if (!any) return;
        std::vector<float>& out = mRayRuns[size_t(r)];
        const size_t at = out.size();
        out.resize(at + nm + size_t(channels) + 1);
        float* e = out.data() + at;
        std::copy(open, open + nm, e);
        std::copy(c, c + channels, e + nm);
        e[nm + size_t(channels)] = a;
        if (a != 0.0f) mOpaque |= 1u << r;
    }

    // --- early termination, per member ---------------------------------------------
    /// RayKernel::compositeLanes' rule for each member and ray of the segment; a ray's
    /// walk ends when every member has terminated it.
    void terminate(const int* lanes, int nl)
    {
        Walker& w = mWalk;
        uint32_t saturatedKnown = 0;
        uint64_t saturatedMeasures[kPacket] = {};
        uint32_t allDone = mAllRays;
        for (size_t j = 0; j < mMembers.size(); ++j) {
            const BatchMember& b = mMembers[j];
            if (b.terminate || b.terminateSaturated) {
                for (int l = 0; l < nl; ++l) {
                    const int r = lanes[l];
                    if ((mDone[j] >> r) & 1u) continue;
                    if ((1.0f - alpha(j)[r]) * b.maxColour > kTerminationTolerance) continue;
                    bool stop = b.terminate;
                    if (!stop) {
                        if (!((saturatedKnown >> r) & 1u)) {
                            saturatedMeasures[r] = saturatedSet(r);
                            saturatedKnown |= 1u << r;
                        }
                        stop = true;
                        for (const int t : b.terms) stop &= ((saturatedMeasures[r] >> t) & 1u) != 0;
                    }
                    if (stop) mDone[j] |= 1u << r;
                }
            }
            allDone &= mDone[j];
        }
        for (int l = 0; l < nl; ++l)
            if ((allDone >> lanes[l]) & 1u) w.mRayState[lanes[l]].done = true;
    }

    /// The walk's measures that are saturated on ray r (RayKernel::saturated's bounds).
    uint64_t saturatedSet(int r)
    {
        Walker& w = mWalk;
        w.saturated(r);  // sets the ray's bounds on the rest of the ray
        const auto& st = w.mRayState[r];
        uint64_t set = 0;
        for (size_t m = 0; m < w.mMeasures.size(); ++m)
            if (w.mMeasures[m]->saturated(w.state(m, r), st.sUpper, st.gUpper)) set |= uint64_t(1) << m;
        return set;
    }

    // --- the pixels ------------------------------------------------------------------
    void finish(int r, size_t pixel, float* const* images)
    {
        const Walker& w = mWalk;
        const auto& st = w.mRayState[r];
        const bool hit = w.mRays[r]->count > 0;
        for (size_t j = 0; j < mMembers.size(); ++j) {
            float* out = images[j] + pixel;
            out[0] = out[1] = out[2] = out[3] = 0.0f;
            if (!hit) continue;
            const BatchMember& b = mMembers[j];
            const TransferFunction& tf = mTransfers[size_t(b.transfer)];
            float rgb[3];
            for (int k = 0; k < 3; ++k) rgb[k] = colour(j, tf.isRamp() ? 0 : k)[r];
            float a = alpha(j)[r];
            if (b.mida && b.gamma > 0.0f) {  // Bruckner & Gröller: (1 − γ)·MIDA(γ = 0) + γ·MIP
                float mipRgb[3] = {0, 0, 0}, mipA;
                if (st.mipS != -1.0f) tf.classify(st.mipS, mipRgb, mipA);  // RayKernel::tfColour
                for (int k = 0; k < 3; ++k) rgb[k] = (1.0f - b.gamma) * rgb[k] + b.gamma * mipRgb[k];
                a = (1.0f - b.gamma) * a + b.gamma;
            }
            out[0] = rgb[0], out[1] = rgb[1], out[2] = rgb[2], out[3] = a;
        }
    }

    Walker mWalk;
    const std::vector<BatchMember>& mMembers;
    const std::vector<TransferFunction>& mTransfers;
    std::vector<Run> mRuns;
    bool mAnyMida = false;
    std::unique_ptr<float[]> mDeltaStore;
    float* mDeltas = nullptr;                 // [measure][cell]
    std::vector<uint64_t> mRows;              // per measure: rows of the block with a δ ≠ 0
    alignas(64) float mMidaDelta[kCells];
    uint64_t mMidaRows = 0;
    std::vector<float> mC;                    // [member][channel][ray]
    std::vector<float> mAlpha;                // [member][ray]
    std::vector<uint32_t> mDone;              // per member: its terminated rays
    uint32_t mAllRays = 0;
    std::vector<int> mActive;
    bool mRecording = false;                  // recordPacket's kernel
    std::vector<float> mRayRuns[kPacket];       // recordPacket: each ray's closed runs
    std::vector<float> mOpen;                 // [ray][measure]: δ that opened the ray's run
    uint32_t mOpaque = 0;                     // rays with a closed run of α > 0
};

}  // namespace ibatm
