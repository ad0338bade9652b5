/// @file ssim.h
/// @brief SSIM (Wang et al. 2004) and MS-SSIM (Wang, Simoncelli & Bovik 2003) on RGB
///        images, each channel separately, then the mean over channels.
///
/// SSIM reproduces scikit-image's `structural_similarity(a, b, gaussian_weights=True,
/// sigma=1.5, use_sample_covariance=False, data_range=1, channel_axis=-1)` (SPEC.md §7):
/// an 11x11 Gaussian window (sigma 1.5, truncate 3.5) applied with
/// scipy.ndimage.gaussian_filter in mode 'reflect', K1 = 0.01, K2 = 0.03, population
/// covariances, then the SSIM map is cropped by (11-1)/2 = 5 samples at each border
/// before the mean. The crop leaves exactly the windows lying inside the image, so the
/// border mode does not change the result. Computed in double precision;
/// tests/unit/image_metrics_test.cpp checks it against scikit-image to 1e-6.
///
/// MS-SSIM follows TensorFlow's `tf.image.ssim_multiscale` (also pytorch_msssim's):
/// the same window over whole ("valid") windows at 5 scales with weights 0.0448,
/// 0.2856, 0.3001, 0.2363, 0.1333; scales 1-4 contribute the mean contrast-structure
/// term cs = (2 sxy + C2) / (sx^2 + sy^2 + C2), scale 5 the mean SSIM (luminance * cs);
/// each factor is clamped at 0 (relu) before the power; between scales a 2x2 mean
/// halves the image, an odd row or column being first padded by repeating the last
/// one (TensorFlow's SYMMETRIC pad). The product is formed per channel, then averaged.
#pragma once

#include "core/image.h"
#include "core/image_filter.h"

#include <array>

namespace ibatm {

/// The smallest width and height MS-SSIM accepts: the 5th scale must still hold one
/// whole 11x11 window, (11 - 1) * 2^4 + 1 = 161.
constexpr int kMsSsimMinSize = 161;

/// Mean SSIM over RGB (toRgb: alpha dropped, grey replicated), data range 1.
/// @throw ValueError if sizes differ or either side is smaller than 11.
double ssim(const Image& a, const Image& b);

/// SSIM's reference half, for comparing many images with one reference: each RGB
/// channel with its Gaussian mean and second moment. A channel equal to the one before
/// it (a grey image) is marked so, and its SSIM is not computed again.
/// ssim(prepareSsim(a), b) is ssim(a, b), bit for bit.
struct SsimReference {
    int width = 0, height = 0;
    std::array<Plane, 3> x, ux, uxx;
    std::array<bool, 3> sameAsPrevious{};  ///< channel c equals channel c - 1
};
/// @throw ValueError if either side is smaller than 11.
SsimReference prepareSsim(const Image& reference);
/// @throw ValueError if the sizes differ.
double ssim(const SsimReference& reference, const Image& b);

/// Five-scale MS-SSIM over RGB, data range 1 (convention in the file comment).
/// @throw ValueError if sizes differ or either side is smaller than kMsSsimMinSize.
double msSsim(const Image& a, const Image& b);

}  // namespace ibatm
