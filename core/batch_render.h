/// @file batch_render.h
/// @brief Many renders of one volume that differ only in how samples are composited.
///
/// Every δ_k of SPEC §4 depends on the ray's samples only, never on the weights, so
/// renders that differ only in their weights (and, for mida, γ) can share one walk of
/// the rays: sample once, compute each measure's δ once, composite one accumulator per
/// render. renderBatch() groups its settings by sharesWalk() and renders each group so.
#pragma once

#include "core/renderer.h"

#include <vector>

namespace ibatm {

/// True when a and b can share one walk of the rays over the same volume.
bool sharesWalk(const RenderSettings& a, const RenderSettings& b);

/// Renders each of `settings` over `volume`, in order. Each image is its separate
/// render()'s within 1e-6 (bit for bit with skipping off). RenderStats::renderMs of a
/// result is its share of its group's time.
std::vector<RenderResult> renderBatch(Volume& volume, const std::vector<RenderSettings>& settings);

}  // namespace ibatm
