/// @file boundary_contrast.cpp
/// @brief The Michelson contrast across a footprint's outline (boundary_contrast.h).
#include "experiments/claims/boundary_contrast.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace ibatm {

namespace {

/// Mean of the RGB channels, one value a pixel.
std::vector<double> luminance(const Image& img)
{
    const Image rgb = toRgb(img);
    std::vector<double> l(size_t(rgb.width) * size_t(rgb.height));
    for (int y = 0; y < rgb.height; ++y)
        for (int x = 0; x < rgb.width; ++x)
            l[size_t(y) * size_t(rgb.width) + size_t(x)] =
                (double(rgb.at(x, y, 0)) + rgb.at(x, y, 1) + rgb.at(x, y, 2)) / 3.0;
    return l;
}

/// Bilinear lookup, clamped to the image.
double bilinear(const std::vector<double>& l, int w, int h, double x, double y)
{
    x = std::clamp(x, 0.0, double(w - 1));
    y = std::clamp(y, 0.0, double(h - 1));
    const int x0 = std::min(int(x), w - 2 < 0 ? 0 : w - 2), y0 = std::min(int(y), h - 2 < 0 ? 0 : h - 2);
    const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
    const double fx = x - x0, fy = y - y0;
    const auto at = [&](int i, int j) { return l[size_t(j) * size_t(w) + size_t(i)]; };
    return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) + fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1));
}

}  // namespace

BoundaryContrast boundaryContrast(const Image& image, const Image& footprint, double radius)
{
    requireSameSize(image, footprint);
    constexpr double kEpsilon = 0.02;
    const int w = image.width, h = image.height;
    const std::vector<double> l = luminance(image), f = luminance(footprint);
    const auto F = [&](int x, int y) { return f[size_t(y) * size_t(w) + size_t(x)]; };
    BoundaryContrast out;
    double sumE = 0, sumStep = 0;
    for (int y = 1; y + 1 < h; ++y)
        for (int x = 1; x + 1 < w; ++x) {
            // An outline pixel: inside (F ≥ 1/2) with a 4-neighbour outside.
            if (F(x, y) < 0.5) continue;
            if (F(x - 1, y) >= 0.5 && F(x + 1, y) >= 0.5 && F(x, y - 1) >= 0.5 && F(x, y + 1) >= 0.5) continue;
            const double gx = 0.5 * (F(x + 1, y) - F(x - 1, y)), gy = 0.5 * (F(x, y + 1) - F(x, y - 1));
            const double g = std::hypot(gx, gy);
            if (!(g > 0)) continue;
            const double nx = gx / g, ny = gy / g;
            const double in = bilinear(l, w, h, x + radius * nx, y + radius * ny);
            const double outside = bilinear(l, w, h, x - radius * nx, y - radius * ny);
            sumE += std::abs(in - outside) / (in + outside + kEpsilon);
            sumStep += std::abs(in - outside);
            ++out.outlinePixels;
        }
    if (out.outlinePixels > 0) {
        out.contrast = sumE / double(out.outlinePixels);
        out.step = sumStep / double(out.outlinePixels);
    }
    return out;
}

}  // namespace ibatm
