/// @file render_kernel_mida.h
/// @brief RayKernel's mida (eq. 2–3): max_intensity's δ scales the running result;
/// γ > 0 blends with MIP after the loop (in lock-step) or, Voreen's way, inside it
/// (one ray at a time).
///
/// Part of render_kernel.h, which includes it after the class.
#pragma once

#include "core/render_kernel.h"

namespace ibatm {

/// β from max_intensity's δ scaled by (1 + γ) also scales the colour; γ > 0 blends
/// with MIP after the loop (finish) or, Voreen's way, inside it.
template <class Sampler>
inline void RayKernel<Sampler>::compositeMida(RayState& st, int l, int n)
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
template <class Sampler>
inline void RayKernel<Sampler>::compositeMidaLanes(const int* lanes, const int64_t* firsts, const int* counts,
                                                    int nl, int span)
{
    const float midaScale = 1.0f + std::min(float(mSettings.compositing.gamma), 0.0f);
    const bool blendsMip = mSettings.compositing.gamma > 0.0;
    alignas(64) float c[3][kPacket], alpha[kPacket], runMax[kPacket], mipS[kPacket];
    alignas(64) int32_t count[kPacket], start[kPacket];
    for (int l = 0; l < kPacket; ++l) {
        const RayState& st = laneState(lanes, nl, l);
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

}  // namespace ibatm
