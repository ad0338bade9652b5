/// @file shared_walk.h
/// @brief One walk of the rays shared by renders that differ only in how they
///        composite (renderBatch), and the recorder's walk of one render (WeightCache).
#pragma once

#include "core/batch_render.h"

#include <cstdint>
#include <string>
#include <vector>

namespace ibatm {

/// BatchKernel's saturation sets are 64-bit masks: a walk holds at most this many measures.
inline constexpr size_t kMaxWalkMeasures = 64;

/// The registry name and resolved parameters (Measure::toString) name what a measure
/// computes; equal keys are one δ stream.
std::string measureKey(const Measure& m);

/// Transfer functions that classify every sample alike.
bool sameTransfer(const TransferFunction& a, const TransferFunction& b);

/// Renders settings[index[j]] into out[index[j]] for every j, in one walk (the settings
/// share it: sharesWalk).
BatchWalk renderSharedWalk(Volume& volume, const std::vector<RenderSettings>& settings,
                           const std::vector<size_t>& index, std::vector<RenderResult>& out);

/// One ibatm render's rays as runs of β = 1 (BatchKernel::recordPacket), a packet of
/// neighbouring rays at a time.
struct RecordedRuns {
    static constexpr int kLanes = 16;     ///< rays of a packet
    struct Packet {
        int rays = 0;
        uint32_t pixel[kLanes] = {};      ///< y·width + x, row 0 on top
        std::vector<float> runs;          ///< BatchKernel::recordPacket's rows
    };
    std::vector<ActiveMeasure> measures;  ///< the render's, bound, in canonical order
    int channels = 3;                     ///< a run's colour channels: 1 for a ramp
    std::vector<Packet> packets;          ///< in no particular order
    RenderStats stats;                    ///< the walk's (renderMs: its time)
    bool complete = false;                ///< false when cancelled or past maxBytes
};

/// Records `settings` (ibatm with measures, float precision) over `volume`, stopping
/// (incomplete) once the runs take more than `maxBytes` or settings.cancel is raised.
RecordedRuns recordRuns(Volume& volume, const RenderSettings& settings, uint64_t maxBytes);

}  // namespace ibatm
