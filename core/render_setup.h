/// @file render_setup.h
/// @brief What a fast render prepares before its rays, for one render (renderer.cpp) and
/// for a batch of renders sharing a walk (batch_render.cpp) alike.
#pragma once

#include "core/render_settings.h"
#include "core/skip_cells.h"
#include "core/volume.h"

#include <cstdint>
#include <optional>

namespace ibatm {

/// How long the preparation took (RenderStats' gradient and skip-grid phases).
struct Preparation {
    double gradientMs = 0, skipGridMs = 0;
};

/// Makes what a render sampling `inputs` (MeasureNeeds bits) needs of the volume: ∇s/G
/// when it reads g, and the macro grid when `macroGrid` (a skipping fast render). Both
/// are idempotent, so a volume rendered again pays nothing. `after` as in
/// DenseField::computeGradients().
Preparation prepareVolume(Volume& volume, uint32_t inputs, bool macroGrid, NativeVoxels after = NativeVoxels::Keep);

/// The smallest empty cell worth a ray's walk (a macro-grid level) for a render that
/// samples `inputs`.
int walkLevel(const Volume& volume, uint32_t inputs);

/// The cells a skipping render in `mode` under `tf` crosses in closed form, or none when
/// it does not skip (skipping off, no macro grid, or a mode that crosses no span).
std::optional<SkipCells> skipCellsFor(const Volume& volume, bool skipping, Mode mode, const TransferFunction& tf,
                                      uint32_t inputs);

}  // namespace ibatm
