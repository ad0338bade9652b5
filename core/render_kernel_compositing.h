/// @file render_kernel_compositing.h
/// @brief RayKernel's dvr and ibatm (eq. 4, 10): classification of the block (the grey
/// ramp, or the transfer function, then opacity correction and shading), β from the
/// measures' w·δ, and the lock-step compositing loop with early termination.
///
/// Part of render_kernel.h, which includes it after the class.
#pragma once

#include "core/render_kernel.h"

namespace ibatm {

/// The grey ramp's opacity of a sample (SPEC §3), written so that it vectorises:
/// the thresholds (TransferFunction::thresholdWindow), then clamp(s · scale, 0, 1)
/// as std::clamp rounds it.
template <class Sampler>
struct RayKernel<Sampler>::GreyRamp {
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

template <class Sampler>
inline auto RayKernel<Sampler>::greyRamp() const -> GreyRamp
{
    return greyRamp(mSettings.transfer);
}

template <class Sampler>
inline auto RayKernel<Sampler>::greyRamp(const TransferFunction& tf) -> GreyRamp
{
    const TransferFunction::Window w = tf.thresholdWindow();
    return {float(tf.opacityScale), float(w.sLo), float(w.sHi), float(w.gLo), float(w.gHi)};
}

/// Classifies and composites the packet's segments (dvr, ibatm, mida).
template <class Sampler>
inline void RayKernel<Sampler>::compositePacket(const int* lanes, const int64_t* firsts, const int* counts, int nl,
                                                 int span)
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

template <class Sampler>
template <bool Modulate>
inline void RayKernel<Sampler>::compositeWith(const int* lanes, const int* counts, int nl, int span, bool fused)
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
template <class Sampler>
inline void RayKernel<Sampler>::modulateLanes(const int* lanes, const int64_t* firsts, const int* counts, int nl,
                                               int span)
{
    LaneArrays arrays;
    const LaneSegments seg = laneSegments(lanes, firsts, counts, nl, span, arrays);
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

/// The packet's segments as the measures' lane paths take them, over per-lane arrays
/// that `arrays` holds (positions computed where a measure reads them).
template <class Sampler>
inline LaneSegments RayKernel<Sampler>::laneSegments(const int* lanes, const int64_t* firsts, const int* counts, int nl,
                                                     int span, LaneArrays& arrays)
{
    for (int l = 0; l < nl; ++l) {
        arrays.first[l] = firsts[l], arrays.count[l] = counts[l];
        arrays.stepOverL[l] = stepOverL(lanes[l]);
    }
    LaneSegments seg;
    seg.stepOverL = arrays.stepOverL;
    seg.lanes = nl, seg.span = span;
    seg.s = mBlockS;
    seg.g = (mInputs & kNeedGradient) ? mBlockG : nullptr;
    seg.first = arrays.first, seg.count = arrays.count;
    if (mInputs & kNeedPosition) {
        lanePositions(span);
        seg.x = mBlockX, seg.y = mBlockY, seg.z = mBlockZ;
    }
    return seg;
}

/// Whether any lane's step differs from Δ0, so opacities need correcting (SPEC §3).
template <class Sampler>
inline bool RayKernel<Sampler>::corrects(const int* lanes, int nl) const
{
    for (int l = 0; l < nl; ++l)
        if (exponentOf(lanes[l]) != 1.0f) return true;
    return false;
}

/// Corrected opacity and premultiplied colour of every sample of the block (only
/// channel 0 when the transfer function is the grey ramp: shading keeps grey grey,
/// so one channel is composited and copied to the others at the end).
template <class Sampler>
inline void RayKernel<Sampler>::classifyBlock(const int* lanes, int nl, int cells)
{
    classifyBlock(mSettings.transfer, mGrey, lanes, nl, cells);
}

/// The same with another transfer function (the batch kernel's members' own);
/// grey = tf.isRamp().
template <class Sampler>
inline void RayKernel<Sampler>::classifyBlock(const TransferFunction& tf, bool grey, const int* lanes, int nl,
                                               int cells)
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

/// dvr and ibatm (eq. 4) for the packet's rays in lock-step, C colour channels.
template <class Sampler>
template <int C, typename RayKernel<Sampler>::Classify From, bool Modulate>
inline void RayKernel<Sampler>::compositeLanes(const int* lanes, const int* counts, int nl, int span)
{
    alignas(64) float c[3][kPacket], alpha[kPacket];
    alignas(64) int count[kPacket];
    for (int l = 0; l < kPacket; ++l) {
        const RayState& st = laneState(lanes, nl, l);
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

}  // namespace ibatm
