/// @file renderer.h
/// @brief Renders a volume with a RenderSettings: the fast path and the float64 reference.
#pragma once

#include "core/image.h"
#include "core/render_settings.h"
#include "core/volume.h"

#include <cstdint>

namespace ibatm {

struct RenderStats {
    double renderMs = 0;           ///< rendering alone (after loading and gradients)
    double gradientMs = 0;         ///< gradient precomputation, when needed
    double skipGridMs = 0;         ///< building the macro cells for empty-space skipping
    double bindMs = 0;             ///< measures' precomputation from the volume (Measure::bind)
    int threads = 0;
    int width = 0, height = 0;
    int64_t rays = 0;              ///< rays that meet the volume
    int64_t samplesNominal = 0;    ///< samples those rays take at the step inside the box
    int64_t samplesEvaluated = 0;  ///< samples actually computed (after skipping)
    /// Where ∇s/G came from: "packed" or "stencil" (dense), "vdb", or "none" (not needed).
    std::string gradientLayout = "none";
    uint64_t volumeBytes = 0;      ///< the volume's voxel arrays (DenseField::volumeBytes; 0 for VDB)
};

struct RenderResult {
    Image image;  ///< RGBA, HDR colour c_dst and α_dst, row 0 on top
    RenderStats stats;
};

/// Renders with `settings.precision`: the float fast path or the float64 reference.
/// Computes first what the settings need: gradients, the macro cells for skipping,
/// and measures bound to the volume (Measure::bind; those marked ActiveMeasure::bound
/// are used as they are). Deterministic for any thread count and tile size.
RenderResult render(Volume& volume, const RenderSettings& settings);

/// render() of a volume that is not rendered again (`ibatm render`): where the render
/// samples only the packed records, the native voxels are freed while they are packed
/// (DenseField::computeGradients with NativeVoxels::Release), so the two never take their
/// full size together; and under `gradients: auto`, records past kOneRenderPackedBytes
/// are not written at all (GradientPolicy::rendersOnce: the stencil layout, whose images
/// agree with the packed layout's to 1e-5). Otherwise the same image and stats as
/// render() but for `volumeBytes`.
RenderResult renderOnce(Volume&& volume, const RenderSettings& settings);

/// The fast path: float, segment-wise measures, tiles over every core. Expects what
/// render() prepares (gradients when needed; bound measures); skips only if
/// volume.macro is built.
RenderResult renderFast(const Volume& volume, const RenderSettings& settings);

/// The plain float64 reference path: one sample at a time, values and gradients
/// from the native voxels in double, no skipping. Slow; for tests and references.
RenderResult renderReference(const Volume& volume, const RenderSettings& settings);

}  // namespace ibatm
