/// @file flip.h
/// @brief LDR-FLIP (Andersson et al. 2020, "FLIP: A Difference Evaluator for
///        Alternating Images", HPG 2020): a per-pixel perceptual error in [0, 1].
///
/// The pipeline follows the paper and the authors' published reference
/// implementation (NVlabs/flip, python/flip_api.py `compute_ldrflip`):
/// - colour: sRGB -> linear RGB -> XYZ -> YCxCz (opponent space, D65); each channel
///   filtered by its contrast-sensitivity Gaussian(s) (paper's constants a1, b1, a2, b2)
///   with replicated borders; back to linear RGB, clamped to [0, 1]; CIELAB with the
///   Hunt adjustment (a, b scaled by 0.01 L); HyAB distance |dL| + ||(da, db)||, raised
///   to q_c = 0.7 and redistributed with p_c = 0.4, p_t = 0.95 against the distance
///   between Hunt-adjusted green and blue;
/// - features: edge (first derivative) and point (second derivative) detectors of
///   Gaussian with w = 0.082 degrees on the normalised achromatic channel
///   (Y + 16) / 116, positive and negative weights normalised to +-1 each; the feature
///   difference max(|dE|, |dP|) of the detector magnitudes, (d / sqrt 2)^q_f, q_f = 0.5;
/// - error = colour^(1 - feature).
/// All filters are Gaussians or products of a 1D function with a Gaussian, so they are
/// applied separably (equal to the reference's 2D filters up to rounding). Inputs are
/// display images: values are clamped to [0, 1] and read as sRGB-encoded; alpha is
/// dropped and grey replicated. Computed in double precision.
#pragma once

#include "core/image.h"
#include "core/image_filter.h"

#include <array>
#include <numbers>

namespace ibatm {

/// Pixels per degree for a 0.7 m wide 3840-pixel monitor seen from 0.7 m, the
/// reference implementation's default: 0.7 * (3840 / 0.7) * pi / 180 = 67.02.
constexpr double kFlipDefaultPixelsPerDegree =
    0.7 * (3840.0 / 0.7) * std::numbers::pi / 180.0;

struct FlipResult {
    double mean = 0.0;  ///< the mean of the error map (rows summed in order)
    Image errorMap;     ///< one channel, values in [0, 1]
};

/// LDR-FLIP of @a test against @a reference.
/// @throw ValueError if the sizes differ or pixelsPerDegree is not finite and > 0.
FlipResult flip(const Image& reference, const Image& test,
                double pixelsPerDegree = kFlipDefaultPixelsPerDegree);

/// The reference's half of FLIP (its filtered colours and features), for comparing
/// many images with one reference: flip(prepareFlip(r), t) is flip(r, t), bit for bit.
struct FlipReference {
    int width = 0, height = 0;
    double pixelsPerDegree = kFlipDefaultPixelsPerDegree;
    std::array<Plane, 3> lab;  ///< CSF-filtered, Hunt-adjusted L*a*b*
    Plane edges, points;       ///< feature magnitudes of the achromatic channel
};
/// @throw ValueError if pixelsPerDegree is not finite and > 0.
FlipReference prepareFlip(const Image& reference,
                          double pixelsPerDegree = kFlipDefaultPixelsPerDegree);
/// @throw ValueError if the sizes differ.
FlipResult flip(const FlipReference& reference, const Image& test);

/// @name Colour transforms of the pipeline, exposed for tests.
/// @{
using Color3 = std::array<double, 3>;
double srgbToLinear(double v);                 ///< the sRGB EOTF (piecewise, 0.04045)
Color3 linearRgbToYCxCz(const Color3& rgb);    ///< via XYZ, D65 white -> (100, 0, 0)
Color3 yCxCzToLinearRgb(const Color3& ycxcz);  ///< the inverse of linearRgbToYCxCz
Color3 linearRgbToHuntLab(
    const Color3& rgb);  ///< CIELAB (D65) with a, b scaled by 0.01 L
/// The HyAB distance between Hunt-adjusted green and blue, the largest in the gamut
/// (before the q_c power).
double flipMaxHyab();
/// @}

}  // namespace ibatm
