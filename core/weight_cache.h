/// @file weight_cache.h
/// @brief An ibatm frame recorded once and composited again for other weights.
///
/// Every δ_k depends on the ray's samples alone, and where every δ is 0, β = 1 and eq. 10
/// is plain front-to-back compositing, which is associative: a run of such samples taken
/// from a state (c, α) ends at (c + (1 − α)·c_run, α + (1 − α)·α_run), where (c_run,
/// α_run) is the run composited from 0. So a ray is kept as its runs, each opened by a
/// sample with some δ ≠ 0 (BatchKernel::recordPacket), and the frame for other weights
/// is, per run, α ← α·β(w, δ) and that update: a few dozen steps per ray instead of
/// hundreds of samples. It is render()'s frame up to rounding (the sums associate
/// differently) and early termination (kTerminationTolerance): within 1e-6, tested
/// (tests/property/weight_cache_test.cpp). The explorer composites weight moves so.
#pragma once

#include "core/renderer.h"
#include "core/shared_walk.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ibatm {

class WeightCache {
public:
    /// Settings a cache can be recorded for: float precision, ibatm with measures.
    static bool recordable(const RenderSettings& s);

    /// Records `settings` (recordable) over `volume`; nullopt when the runs would take
    /// more than `maxBytes` or settings.cancel was raised.
    static std::optional<WeightCache> record(Volume& volume, const RenderSettings& settings, uint64_t maxBytes);

    /// True when `s` is the recorded frame but for the weights of the recorded measures
    /// (a recorded measure that `s` does not name has weight 0 in it).
    bool serves(const RenderSettings& s) const;

    /// True when a and b are recordable frames that differ at most in their measures
    /// and weights (and tone map): a cache of either serves the other with its measures.
    static bool sameButWeights(const RenderSettings& a, const RenderSettings& b);

    /// The frame of `s` (serves(s)). Its stats are the recording's, but renderMs is the
    /// composite's and samplesEvaluated 0 (no sample is taken).
    RenderResult composite(const RenderSettings& s) const;

    uint64_t bytes() const;      ///< the runs' floats
    int64_t runs() const;        ///< run slots over every packet (rows × lanes: padding included)
    const RenderStats& recording() const { return mRecording; }
    /// The recorded measures, bound, in canonical order.
    const std::vector<ActiveMeasure>& measures() const { return mSettings.compositing.measures; }

private:
    RenderSettings mSettings;          // as recorded (its weights do not matter)
    std::vector<std::string> mKeys;    // measureKey of each recorded measure, canonical order
    int mChannels = 3;
    std::vector<RecordedRuns::Packet> mPackets;
    RenderStats mRecording;
};

}  // namespace ibatm
