/// @file tonemap.h
/// @brief The display mapping of SPEC.md §5, from the HDR result to the 8-bit image.
#pragma once

#include "core/image.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace ibatm {

/// Maps each colour channel c of @a hdr to
///     y = clamp(contrast * (brightness * c - 0.5) + 0.5, 0, 1)^(1 / gamma)
/// (SPEC.md §5; defaults 1, 1, 1 leave [0, 1] unchanged and clamp the rest).
/// The result is RGB: alpha is dropped and grey is replicated (toRgb). A non-finite
/// sample is treated as c = 0, so the output never holds NaN.
/// @throw ValueError unless brightness and contrast are finite and gamma is finite and >
/// 0.
Image toneMap(const Image& hdr, double brightness = 1.0, double contrast = 1.0,
              double gamma = 1.0);

/// toneMap()'s mapping of one channel value, with 1/gamma given: the one formula every
/// display image (the PNG, the explorer's frames) comes from. At 1/gamma = 1 the power
/// is y itself (pow is exact there), so it is skipped.
inline float toneMapValue(float v, double brightness, double contrast, double invGamma)
{
    const double c = std::isfinite(v) ? static_cast<double>(v) : 0.0;
    const double y = std::clamp(contrast * (brightness * c - 0.5) + 0.5, 0.0, 1.0);
    return static_cast<float>(invGamma == 1.0 ? y : std::pow(y, invGamma));
}

/// The 8-bit value of a display value in [0, 1], as the PNG stores it (NaN → 0).
inline std::uint8_t displayByte(float v)
{
    if (std::isnan(v)) return 0;
    return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

}  // namespace ibatm
