/// @file boundary_contrast.h
/// @brief How clearly an image shows the outline of a labelled structure.
///
/// The structure's footprint F is an image of the same view in which the pixels whose
/// rays cross the structure are bright (a MIP of the structure's 0/1 mask). Its outline
/// is where F crosses 1/2. At every outline pixel p, with n the unit normal ∇F / |∇F|
/// (pointing into the footprint) and L the image's luminance (mean of R, G, B, bilinear):
///
///     e(p) = |L(p + r n) − L(p − r n)| / (L(p + r n) + L(p − r n) + ε)
///
/// the Michelson contrast across the outline at r = 2 pixels, ε = 0.02 (so black on both
/// sides is 0, not 0/0). The boundary contrast is the mean of e over the outline pixels:
/// 0 where the image does not change across the structure's outline (the structure is
/// hidden), up to 1 for black on one side and light on the other. It does not change
/// when the image is scaled in brightness (but for ε).
#pragma once

#include "core/image.h"

#include <cstdint>

namespace ibatm {

struct BoundaryContrast {
    double contrast = 0;     ///< mean e over the outline pixels (0 when there are none)
    double step = 0;         ///< mean |L(p + r n) − L(p − r n)|, in display units
    int64_t outlinePixels = 0;
};

/// @throw ValueError when the images differ in size.
BoundaryContrast boundaryContrast(const Image& image, const Image& footprint, double radius = 2.0);

}  // namespace ibatm
