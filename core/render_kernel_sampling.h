/// @file render_kernel_sampling.h
/// @brief RayKernel's sampling: the packet's segments into the block, across the lanes
/// (s, ∇s, g = min(1, |∇s/G|), positions), and one lane's column into a ray's Segment
/// for the paths that take one ray at a time.
///
/// Part of render_kernel.h, which includes it after the class.
#pragma once

#include "core/render_kernel.h"

namespace ibatm {

/// The segments into the block (with g where the render reads it), each ray moved past
/// its own; returns the samples taken.
template <class Sampler>
inline int64_t RayKernel<Sampler>::sampleSegments(const PacketSegments& seg)
{
    samplePacket(seg.lanes, seg.firsts, seg.nl, seg.span);
    if (mInputs & kNeedGradient) gradientMagnitudes(seg.span * kPacket);
    int64_t samples = 0;
    for (int l = 0; l < seg.nl; ++l) {
        samples += seg.counts[l];
        mRayState[seg.lanes[l]].next += seg.counts[l];
    }
    return samples;
}

/// The segments [firsts[l], firsts[l] + span) of the rays in lanes[0..nl), into mBlock*.
template <class Sampler>
inline void RayKernel<Sampler>::samplePacket(const int* lanes, const int64_t* firsts, int nl, int span)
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
template <class Sampler>
inline void RayKernel<Sampler>::lanePositions(int span)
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
template <class Sampler>
inline void RayKernel<Sampler>::gradientMagnitudes(int cells)
{
#pragma omp simd
    for (int b = 0; b < cells; ++b)
        mBlockG[b] = std::min(1.0f, std::sqrt(mBlockGx[b] * mBlockGx[b] + mBlockGy[b] * mBlockGy[b] +
                                              mBlockGz[b] * mBlockGz[b]));
}

/// Copies lane l's column of the block into the ray's segment arrays.
template <class Sampler>
inline void RayKernel<Sampler>::loadSegment(int r, int l, int64_t first, int n)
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

}  // namespace ibatm
