/// @file batch_render.h
/// @brief Many renders of one volume that differ only in how samples are composited.
///
/// Every δ_k of SPEC §4 depends on the ray's samples only, never on the weights, so
/// renders that differ only in their weights (and, for mida, γ; and in their transfer
/// functions) can share one walk of the rays: sample once, compute each measure's δ
/// once, classify once per transfer function, composite one accumulator per render
/// (core/batch_kernel.h). renderBatch() groups its settings by sharesWalk() and
/// renders each group so, in walks of at most kMembersPerWalk renders.
#pragma once

#include "core/renderer.h"

#include <cstdint>
#include <vector>

namespace ibatm {

/// True when a and b can share one walk of the rays over the same volume: float
/// precision; dvr, ibatm or mida (not Voreen's in-loop blend with γ > 0); the same
/// camera, sampling, skipping and shading. What only classifies or composites may
/// differ: weights, measures, γ, the mode among dvr/ibatm/mida, the transfer function
/// (points, opacity scale, thresholds), and what changes no bit of the image (tonemap,
/// tile size, threads). mida shares with dvr and ibatm only without skipping (mida never
/// skips, so the shared walk would cost them theirs).
bool sharesWalk(const RenderSettings& a, const RenderSettings& b);

/// Renders each of `settings` over `volume`, in order. Each image is its separate
/// render()'s within 1e-6 (bit for bit with skipping off). RenderStats::renderMs of a
/// result is its share of its group's time.
std::vector<RenderResult> renderBatch(Volume& volume, const std::vector<RenderSettings>& settings);

/// Renders per walk. A tile's state per render is 16 rays × RGBA (256 B, 32 KiB for 128:
/// in L2 beside the walk's 60 KiB of sample blocks); on the peers' view the 121-point
/// grid took 558 / 299 / 263 ms of CPU in walks of 32 / 64 / 128 (results/bench/batch.md).
inline constexpr size_t kMembersPerWalk = 128;

/// One walk of renderBatch: the renders it composited and what it cost.
struct BatchWalk {
    std::vector<size_t> members;   ///< indices into the settings, ascending
    double renderMs = 0;           ///< the walk's time (the sum of its members' renderMs)
    int64_t samplesEvaluated = 0;  ///< samples the walk took (each member's samplesEvaluated)
};

/// renderBatch, also listing its walks (a render alone is a walk of one) in `walks`
/// (unless null), with walks of at most `membersPerWalk` renders.
std::vector<RenderResult> renderBatch(Volume& volume, const std::vector<RenderSettings>& settings,
                                      std::vector<BatchWalk>* walks, size_t membersPerWalk = kMembersPerWalk);

}  // namespace ibatm
