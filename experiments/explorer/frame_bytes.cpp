#include "experiments/explorer/frame_bytes.h"

#include "core/tonemap.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstdint>

namespace ibatm {

std::string frameBytes(const Image& hdr, const ToneMapSettings& t, int channels)
{
    const size_t pixels = size_t(hdr.width) * size_t(hdr.height);
    std::string out(pixels * size_t(channels), '\0');
    // toRgb: grey (and grey + alpha) is replicated, a 4th channel dropped.
    const int in = hdr.channels;
    const bool grey = in < 3;
    const double invGamma = 1.0 / t.gamma;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, pixels, 4096), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t p = r.begin(); p < r.end(); ++p) {
            const float* src = &hdr.pixels[p * size_t(in)];
            auto* dst = reinterpret_cast<uint8_t*>(&out[p * size_t(channels)]);
            for (int c = 0; c < 3; ++c)
                dst[c] = displayByte(toneMapValue(src[grey ? 0 : c], t.brightness, t.contrast, invGamma));
            if (channels == 4) dst[3] = 255;
        }
    });
    return out;
}

}  // namespace ibatm
