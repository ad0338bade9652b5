#include "core/ssim.h"

#include "core/errors.h"
#include "core/image_filter.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>


namespace ibatm {

namespace {

constexpr double kSigma = 1.5;
constexpr int kRadius = 5;           // int(3.5 * 1.5 + 0.5), scikit-image's truncate
constexpr double kC1 = 0.01 * 0.01;  // (K1 * data range)^2, range 1
constexpr double kC2 = 0.03 * 0.03;  // (K2 * data range)^2

struct SsimMeans {
    double ssim = 0.0;  ///< mean of luminance * cs
    double cs = 0.0;    ///< mean of the contrast-structure term alone
};

Plane product(const Plane& a, const Plane& b)
{
    Plane p(a.width, a.height);
    for (std::size_t i = 0; i < p.values.size(); ++i)
        p.values[i] = a.values[i] * b.values[i];
    return p;
}

const std::vector<double>& window()
{
    static const std::vector<double> k = gaussianKernel(kSigma, kRadius);
    return k;
}

Plane filtered(const Plane& p) { return correlateSeparable(p, window(), window(), Border::Reflect); }

/// The cropped means of the SSIM and cs maps of one channel (scikit-image's algebra),
/// given the x side's filtered mean and second moment.
SsimMeans channelSsim(const Plane& x, const Plane& ux, const Plane& uxx, const Plane& y)
{
    const Plane uy = filtered(y);
    const Plane uyy = filtered(product(y, y)), uxy = filtered(product(x, y));
    Plane s(x.width, x.height), cs(x.width, x.height);
    for (std::size_t i = 0; i < s.values.size(); ++i) {
        const double mx = ux.values[i], my = uy.values[i];
        const double vx = uxx.values[i] - mx * mx;
        const double vy = uyy.values[i] - my * my;
        const double vxy = uxy.values[i] - mx * my;
        const double a1 = 2.0 * mx * my + kC1, a2 = 2.0 * vxy + kC2;
        const double b1 = mx * mx + my * my + kC1, b2 = vx + vy + kC2;
        s.values[i] = (a1 * a2) / (b1 * b2);
        cs.values[i] = a2 / b2;
    }
    return {croppedMean(s, kRadius), croppedMean(cs, kRadius)};
}

SsimMeans channelSsim(const Plane& x, const Plane& y)
{
    return channelSsim(x, filtered(x), filtered(product(x, x)), y);
}

/// Channel c of an RGB image equals channel c - 1.
bool sameAsPrevious(const Image& rgb, int c)
{
    for (std::size_t i = 0; i < rgb.pixels.size(); i += 3)
        if (rgb.pixels[i + c] != rgb.pixels[i + c - 1]) return false;
    return true;
}

void requireAtLeast(const Image& a, int minSize, const char* metric)
{
    if (a.width < minSize || a.height < minSize) {
        throw ValueError(std::string(metric) + " needs images of at least " +
                         std::to_string(minSize) + "x" + std::to_string(minSize) +
                         " pixels, got " + std::to_string(a.width) + "x" +
                         std::to_string(a.height));
    }
}

/// Halves a plane by 2x2 means; an odd last row or column is repeated first.
Plane downsample(const Plane& p)
{
    const int w = (p.width + 1) / 2, h = (p.height + 1) / 2;
    Plane out(w, h);
    tbb::parallel_for(0, h, [&](int y) {
        const int y0 = 2 * y, y1 = std::min(2 * y + 1, p.height - 1);
        for (int x = 0; x < w; ++x) {
            const int x0 = 2 * x, x1 = std::min(2 * x + 1, p.width - 1);
            out.at(x, y) =
                0.25 * (p.at(x0, y0) + p.at(x1, y0) + p.at(x0, y1) + p.at(x1, y1));
        }
    });
    return out;
}

}  // namespace

SsimReference prepareSsim(const Image& reference)
{
    requireAtLeast(reference, 2 * kRadius + 1, "SSIM");
    const Image rgb = toRgb(reference);
    SsimReference r;
    r.width = reference.width;
    r.height = reference.height;
    for (int c = 0; c < 3; ++c) {
        r.sameAsPrevious[c] = c > 0 && sameAsPrevious(rgb, c);
        if (r.sameAsPrevious[c]) continue;  // its planes stay empty: channel c - 1's serve
        r.x[c] = planeOf(rgb, c);
        r.ux[c] = filtered(r.x[c]);
        r.uxx[c] = filtered(product(r.x[c], r.x[c]));
    }
    return r;
}

double ssim(const SsimReference& ref, const Image& b)
{
    if (ref.width != b.width || ref.height != b.height)
        throw ValueError("images differ in size: " + std::to_string(ref.width) + "x" + std::to_string(ref.height) +
                         " and " + std::to_string(b.width) + "x" + std::to_string(b.height));
    const Image rb = toRgb(b);
    double sum = 0.0, value = 0.0;
    int source = 0;  // the reference channel whose planes channel c uses
    for (int c = 0; c < 3; ++c) {
        if (!ref.sameAsPrevious[c]) source = c;
        // Equal channels on both sides give the same value: computed once, summed three times.
        if (!(ref.sameAsPrevious[c] && sameAsPrevious(rb, c)))
            value = channelSsim(ref.x[source], ref.ux[source], ref.uxx[source], planeOf(rb, c)).ssim;
        sum += value;
    }
    return sum / 3.0;
}

double ssim(const Image& a, const Image& b)
{
    requireSameSize(a, b);
    return ssim(prepareSsim(a), b);
}

double msSsim(const Image& a, const Image& b)
{
    static constexpr std::array<double, 5> kWeights = {0.0448, 0.2856, 0.3001, 0.2363,
                                                       0.1333};
    requireSameSize(a, b);
    requireAtLeast(a, kMsSsimMinSize, "MS-SSIM");
    const Image ra = toRgb(a), rb = toRgb(b);
    double sum = 0.0;
    for (int c = 0; c < 3; ++c) {
        Plane x = planeOf(ra, c), y = planeOf(rb, c);
        double value = 1.0;
        for (std::size_t scale = 0; scale < kWeights.size(); ++scale) {
            const SsimMeans m = channelSsim(x, y);
            const bool last = scale + 1 == kWeights.size();
            value *= std::pow(std::max(last ? m.ssim : m.cs, 0.0), kWeights[scale]);
            if (!last) {
                x = downsample(x);
                y = downsample(y);
            }
        }
        sum += value;
    }
    return sum / 3.0;
}

}  // namespace ibatm
