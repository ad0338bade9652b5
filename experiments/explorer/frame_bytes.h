/// @file frame_bytes.h
/// @brief A rendered frame as the bytes the page draws: toneMapValue() and displayByte()
///        (core/tonemap.h, as toneMap() and the PNG use them), in one pass on every core.
///
/// RGBA8 (alpha 255) is the layout of a canvas's ImageData, so the page puts it as it
/// arrives, without a copy per pixel. The per-value functions are toneMap's and the PNG's,
/// so the bytes are the PNG's that `ibatm render` writes (tests/explorer).
/// Separately, the tone map and the conversion took ~30 ms of a 512² frame on one core.
#pragma once

#include "core/image.h"
#include "core/render_settings.h"

#include <string>

namespace ibatm {

/// @param channels 3 (RGB8) or 4 (RGBA8); rows top first, as the image holds them.
/// The settings must be valid (ExplorerSession::parse checked them as toneMap would).
std::string frameBytes(const Image& hdr, const ToneMapSettings& tonemap, int channels);

}  // namespace ibatm
