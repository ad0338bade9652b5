/// @file head_phantom.cpp
/// @brief The head phantom's anatomy: its ellipsoids, their order, values and labels.
#include "core/head_phantom.h"

#include "core/generators.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ibatm {

namespace {

/// An axis-aligned ellipsoid: centre, semi-axes, the value and label it paints.
struct Layer {
    double x0, y0, z0, a, b, c;
    double value;
    HeadLabel label;
};

// Painted in this order, each over the ones before. Sizes in units of [-1, 1]^3
// (a voxel at 128³ is 2/127 ≈ 0.0157): the skull shell is 0.10 thick (6.4 voxels at
// 128³), the bone round each sinus at least 0.06 (4 voxels).
constexpr Layer kLayers[] = {
    //   x0     y0     z0     a      b      c     value  label
    {0.00, 0.00, 0.00, 0.72, 0.90, 0.86, 0.30, kHeadSoftTissue},   // scalp, soft tissue
    {0.00, 0.00, 0.00, 0.66, 0.84, 0.80, 0.80, kHeadBone},         // skull vault
    {0.00, 0.02, 0.08, 0.56, 0.74, 0.66, 0.12, kHeadCsf},          // inside the skull
    {0.00, -0.46, -0.42, 0.40, 0.28, 0.30, 0.88, kHeadBone},       // skull base and face
    {-0.17, -0.52, -0.48, 0.11, 0.12, 0.14, 0.00, kHeadSinus},     // maxillary sinus, right
    {0.17, -0.52, -0.48, 0.11, 0.12, 0.14, 0.00, kHeadSinus},      // maxillary sinus, left
    {0.00, -0.58, -0.30, 0.14, 0.06, 0.07, 0.00, kHeadSinus},      // frontal sinus
    {0.00, -0.36, -0.36, 0.07, 0.08, 0.07, 0.00, kHeadSinus},      // sphenoid sinus
    {-0.30, 0.08, -0.45, 0.10, 0.22, 0.06, 0.95, kHeadBone},       // petrous ridge, right
    {0.30, 0.08, -0.45, 0.10, 0.22, 0.06, 0.95, kHeadBone},        // petrous ridge, left
    {0.00, 0.04, 0.12, 0.53, 0.70, 0.58, 0.42, kHeadGreyMatter},   // cortex
    {0.00, 0.06, 0.14, 0.42, 0.57, 0.44, 0.52, kHeadWhiteMatter},  // white matter
    {-0.10, 0.04, 0.16, 0.06, 0.26, 0.11, 0.12, kHeadVentricle},   // lateral ventricle, right
    {0.10, 0.04, 0.16, 0.06, 0.26, 0.11, 0.12, kHeadVentricle},    // lateral ventricle, left
    {0.24, 0.30, 0.30, 0.035, 0.035, 0.035, 1.00, kHeadCalcification},  // a calcification
};

/// First-order signed distance to the ellipsoid's surface, (k − 1) / |∇k| with
/// k = |((x − x0)/a, (y − y0)/b, (z − z0)/c)|: exact on the surface's normal to first order.
double signedDistance(const Layer& e, double x, double y, double z)
{
    const double u = (x - e.x0) / e.a, v = (y - e.y0) / e.b, w = (z - e.z0) / e.c;
    const double k = std::sqrt(u * u + v * v + w * w);
    if (k < 1e-12) return -std::min({e.a, e.b, e.c});
    const double gu = u / e.a, gv = v / e.b, gw = w / e.c;
    return (k - 1.0) * k / std::sqrt(gu * gu + gv * gv + gw * gw);
}

/// The blurred inside indicator: 0.5 erfc(d / (σ √2)), exactly 0 or 1 beyond 6σ.
double inside(double d, double sigma)
{
    if (d > 6 * sigma) return 0.0;
    if (d < -6 * sigma) return 1.0;
    return 0.5 * std::erfc(d / (sigma * std::numbers::sqrt2));
}

}  // namespace

const std::vector<std::string>& headLabelNames()
{
    static const std::vector<std::string> names = {"air",         "soft_tissue",  "bone",
                                                   "sinus",       "csf",          "grey_matter",
                                                   "white_matter", "ventricle",   "calcification"};
    return names;
}

double headPhantomValue(double x, double y, double z, double sigma)
{
    double v = 0.0;
    for (const Layer& e : kLayers) {
        const double m = inside(signedDistance(e, x, y, z), sigma);
        if (m > 0) v += m * (e.value - v);
    }
    return v;
}

int headPhantomLabel(double x, double y, double z)
{
    int label = kHeadAir;
    for (const Layer& e : kLayers)
        if (signedDistance(e, x, y, z) <= 0) label = e.label;
    return label;
}

double headPhantomNoise(uint64_t seed, uint64_t index)
{
    // Two uniforms from disjoint index streams; 1 − u lies in (0, 1], so the log is finite.
    const double u1 = 1.0 - double(noiseValue(seed, 2 * index));
    const double u2 = double(noiseValue(seed, 2 * index + 1));
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace ibatm
