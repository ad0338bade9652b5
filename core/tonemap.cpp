#include "core/tonemap.h"

#include "core/errors.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace ibatm {

Image toneMap(const Image& hdr, double brightness, double contrast, double gamma)
{
    if (!std::isfinite(brightness))
        throw ValueError("tonemap.brightness must be finite, got " +
                         std::to_string(brightness));
    if (!std::isfinite(contrast))
        throw ValueError("tonemap.contrast must be finite, got " +
                         std::to_string(contrast));
    if (!std::isfinite(gamma) || gamma <= 0.0) {
        throw ValueError("tonemap.gamma must be finite and > 0, got " +
                         std::to_string(gamma));
    }
    Image out = toRgb(hdr);
    const double invGamma = 1.0 / gamma;
    for (float& v : out.pixels) v = toneMapValue(v, brightness, contrast, invGamma);
    return out;
}

}  // namespace ibatm
