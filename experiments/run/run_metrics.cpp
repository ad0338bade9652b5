#include "experiments/run/run_metrics.h"

#include "core/image_metrics.h"

#include <cmath>

namespace ibatm {

std::string metricsKey(const ExperimentSpec& spec)
{
    std::string k = spec.compareHdr ? "hdr:" : "display:";
    for (const auto& m : spec.metrics) k += m + ",";
    return k;
}

namespace {

constexpr double kCoveredLevel = 0.05;

}  // namespace

std::map<std::string, double> computeMetrics(const ExperimentSpec& spec, const Image& display, const Image& hdr,
                                             const Image* refDisplay, const Image* refHdr)
{
    std::map<std::string, double> out;
    bool needRef = false;
    for (const auto& m : spec.metrics) needRef |= metricNeedsReference(m);
    if (needRef && refDisplay) {
        const ImageMetrics im =
            spec.compareHdr ? computeImageMetrics(*refHdr, hdr) : computeImageMetrics(*refDisplay, display);
        const std::map<std::string, double> all = {{"mse", im.mse},   {"rmse", im.rmse}, {"max_abs_error", im.maxAbsError},
                                                   {"psnr", im.psnr}, {"ssim", im.ssim}, {"ms_ssim", im.msSsim.value_or(NAN)},
                                                   {"flip", im.flip}};
        for (const auto& m : spec.metrics)
            if (metricNeedsReference(m)) out[m] = all.at(m);
    }
    // Image statistics of the display image: what a viewer sees. A pixel counts as
    // covered when its mean display value reaches kCoveredLevel (13/255): every ray
    // through non-zero data gives some colour, so "not black" would not change with
    // the weights; "clearly visible" does.
    double sum = 0;
    int64_t covered = 0;
    const Image rgb = toRgb(display);
    for (int y = 0; y < rgb.height; ++y) {
        double row = 0;
        for (int x = 0; x < rgb.width; ++x) {
            const float r = rgb.at(x, y, 0), g = rgb.at(x, y, 1), b = rgb.at(x, y, 2);
            row += double(r) + g + b;
            if ((double(r) + g + b) / 3 >= kCoveredLevel) ++covered;
        }
        sum += row;
    }
    const double pixels = double(rgb.width) * rgb.height;
    for (const auto& m : spec.metrics) {
        if (m == "mean_brightness") out[m] = pixels > 0 ? sum / (3 * pixels) : NAN;
        if (m == "coverage") out[m] = pixels > 0 ? double(covered) / pixels : NAN;
    }
    return out;
}

}  // namespace ibatm
