/// @file render_kernel_projection.h
/// @brief RayKernel's projection modes (mip, minip, mgmp in lock-step; average and
/// attenuated_mip one ray at a time) and each mode's pixel at the end of its ray.
///
/// Part of render_kernel.h, which includes it after the class.
#pragma once

#include "core/render_kernel.h"

namespace ibatm {

/// The unshaded, unpremultiplied TF colour at s (the projection modes' colour).
template <class Sampler>
inline void RayKernel<Sampler>::tfColour(float s, float rgb[3]) const
{
    float a;
    mSettings.transfer.classify(s, rgb, a);
}

/// mip and minip (block = s) and mgmp (block = g) for the packet in lock-step: the
/// running maximum (or minimum) of each lane's column.
template <class Sampler>
inline void RayKernel<Sampler>::projectLanes(const float* block, const int* lanes, const int* counts, int nl,
                                              int span, bool max)
{
    alignas(64) float best[kPacket];
    alignas(64) int count[kPacket];
    const bool g = block == mBlockG;
    for (int l = 0; l < kPacket; ++l) {
        const RayState& st = laneState(lanes, nl, l);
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
template <class Sampler>
inline void RayKernel<Sampler>::project(RayState& st, int n)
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

/// Ray r's pixel (RGBA) from what its mode carried to the end of the ray.
template <class Sampler>
inline void RayKernel<Sampler>::finish(int r, float out[4]) const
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

}  // namespace ibatm
