#include "experiments/run/run_metrics.h"

#include "core/flip.h"
#include "core/image_metrics.h"
#include "core/ssim.h"
#include "experiments/claims/boundary_contrast.h"

#include <algorithm>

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
                                             const RenderImagePair* reference)
{
    std::map<std::string, double> out;
    const auto wanted = [&](const char* m) {
        return std::find(spec.metrics.begin(), spec.metrics.end(), m) != spec.metrics.end();
    };
    if (reference) {
        // Only the metrics the experiment asks for: each is what computeImageMetrics
        // would give (same functions, same order), without the others' cost.
        const Image& a = spec.compareHdr ? reference->hdr : reference->display;
        const Image& b = spec.compareHdr ? hdr : display;
        if (wanted("mse") || wanted("rmse")) {
            const double e = mse(a, b);
            if (wanted("mse")) out["mse"] = e;
            if (wanted("rmse")) out["rmse"] = std::sqrt(e);
        }
        if (wanted("max_abs_error")) out["max_abs_error"] = maxAbsError(a, b);
        if (wanted("psnr")) out["psnr"] = psnr(a, b, defaultPeak(a));
        if (wanted("ssim")) {
            requireSameSize(a, b);
            out["ssim"] = ssim(reference->ssimReference(spec.compareHdr), b);
        }
        if (wanted("ms_ssim"))
            out["ms_ssim"] = a.width >= kMsSsimMinSize && a.height >= kMsSsimMinSize ? msSsim(a, b) : NAN;
        // Against the reference's display image, whatever `compare` says: it is the
        // footprint of a labelled structure (experiments/claims/boundary_contrast.h).
        if (wanted("boundary_contrast")) out["boundary_contrast"] = boundaryContrast(display, reference->display).contrast;
        if (wanted("flip")) {
            requireSameSize(a, b);
            out["flip"] = flip(reference->flipReference(spec.compareHdr), b).mean;
        }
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
