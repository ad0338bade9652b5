#include "core/weight_cache.h"

#include "core/shared_walk.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <limits>

namespace ibatm {

bool WeightCache::recordable(const RenderSettings& s)
{
    return s.precision == Precision::Float && s.compositing.mode == Mode::Ibatm && !s.compositing.measures.empty() &&
           s.compositing.measures.size() <= kMaxWalkMeasures;
}

std::optional<WeightCache> WeightCache::record(Volume& volume, const RenderSettings& settings, uint64_t maxBytes)
{
    if (!recordable(settings)) return std::nullopt;
    RecordedRuns rec = recordRuns(volume, settings, maxBytes);
    if (!rec.complete) return std::nullopt;
    WeightCache c;
    c.mSettings = settings;
    c.mSettings.cancel = {};
    c.mSettings.compositing.measures = rec.measures;
    for (const auto& m : rec.measures) c.mKeys.push_back(measureKey(*m.measure));
    c.mChannels = rec.channels;
    c.mPackets = std::move(rec.packets);
    c.mRecording = rec.stats;
    return c;
}

bool WeightCache::sameButWeights(const RenderSettings& a, const RenderSettings& b)
{
    if (!recordable(a) || b.precision != Precision::Float || b.compositing.mode != Mode::Ibatm) return false;
    // Compared with a's measures in place of b's: a subset that needs no gradients
    // samples s from the native voxels alone, which differs by rounding only.
    RenderSettings walk = b;
    walk.compositing.measures = a.compositing.measures;
    return sharesWalk(a, walk) && sameTransfer(a.transfer, b.transfer);
}

bool WeightCache::serves(const RenderSettings& s) const
{
    if (!sameButWeights(mSettings, s)) return false;
    for (const auto& m : s.compositing.measures)
        if (std::find(mKeys.begin(), mKeys.end(), measureKey(*m.measure)) == mKeys.end()) return false;
    return true;
}

RenderResult WeightCache::composite(const RenderSettings& s) const
{
    const auto start = std::chrono::steady_clock::now();
    // The weights as RayKernel rounds them, 0 for a recorded measure `s` leaves out: then
    // Σ w·δ adds +0 where the render adds nothing, the same bits.
    const size_t nt = mKeys.size();
    std::vector<float> w(nt, 0.0f);
    for (const auto& m : s.compositing.measures) {
        const size_t t = size_t(std::find(mKeys.begin(), mKeys.end(), measureKey(*m.measure)) - mKeys.begin());
        w[t] = float(std::min(m.weight, double(std::numeric_limits<float>::max())));
    }
    const int width = mRecording.width, height = mRecording.height;
    RenderResult r;
    r.image.width = width, r.image.height = height, r.image.channels = 4;
    r.image.pixels.assign(size_t(width) * size_t(height) * 4, 0.0f);
    const size_t stride = nt + size_t(mChannels) + 1;
    const bool grey = mChannels == 1;
    // Packet by packet, each row of runs on every lane at once (a ray's own operations
    // are the scalar ones, in its order).
    constexpr int kLanes = RecordedRuns::kLanes;
    const size_t row = stride * kLanes;
    const int channels = mChannels;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, mPackets.size(), 64), [&](const tbb::blocked_range<size_t>& range) {
        for (size_t q = range.begin(); q < range.end(); ++q) {
            const RecordedRuns::Packet& p = mPackets[q];
            alignas(64) float c[3][kLanes] = {}, a[kLanes] = {};
            for (const float* run = p.runs.data(); run < p.runs.data() + p.runs.size(); run += row) {
                alignas(64) float sum[kLanes] = {};
                for (size_t t = 0; t < nt; ++t) {
                    const float wt = w[t];
#pragma omp simd
                    for (int l = 0; l < kLanes; ++l) sum[l] += wt * run[t * kLanes + size_t(l)];
                }
                const float* cRun = run + nt * kLanes;
                const float* aRun = run + (stride - 1) * kLanes;
#pragma omp simd
                for (int l = 0; l < kLanes; ++l) {
                    float x = sum[l];
                    x = x < 0.0f ? 0.0f : x;
                    x = 1.0f < x ? 1.0f : x;
                    const float am = a[l] * (1.0f - x);  // eq. 10, at the run's first sample
                    const float k = 1.0f - am;
                    for (int ch = 0; ch < channels; ++ch)
                        c[ch][l] = c[ch][l] + k * cRun[size_t(ch) * kLanes + size_t(l)];
                    a[l] = am + k * aRun[l];
                }
            }
            for (int i = 0; i < p.rays; ++i) {
                float* out = &r.image.pixels[size_t(p.pixel[i]) * 4];
                for (int ch = 0; ch < 3; ++ch) out[ch] = c[grey ? 0 : ch][i];
                out[3] = a[i];
            }
        }
    });
    r.stats = mRecording;
    r.stats.renderMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    r.stats.samplesEvaluated = 0;
    r.stats.gradientMs = r.stats.skipGridMs = r.stats.bindMs = 0;
    return r;
}

uint64_t WeightCache::bytes() const
{
    uint64_t b = 0;
    for (const auto& p : mPackets) b += sizeof(p) + p.runs.size() * sizeof(float);
    return b;
}

int64_t WeightCache::runs() const
{
    uint64_t floats = 0;
    for (const auto& p : mPackets) floats += p.runs.size();
    return int64_t(floats / (mKeys.size() + size_t(mChannels) + 1));
}

}  // namespace ibatm
