#include "core/flip.h"

#include "core/errors.h"
#include "core/image_filter.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>


namespace ibatm {

namespace {

// Exponents and redistribution constants, as published.
constexpr double kQc = 0.7;
constexpr double kQf = 0.5;
constexpr double kPc = 0.4;
constexpr double kPt = 0.95;

// D65 white and its inverse, as in the reference implementation.
constexpr Color3 kWhite = {0.950428545, 1.000000000, 1.088900371};
constexpr Color3 kInvWhite = {1.052156925, 1.000000000, 0.918357670};

Color3 linearRgbToXyz(const Color3& c)
{
    // sRGB primaries with D65 white, exact rational form.
    return {(10135552.0 * c[0] + 8788810.0 * c[1] + 4435075.0 * c[2]) / 24577794.0,
            (2613072.0 * c[0] + 8788810.0 * c[1] + 887015.0 * c[2]) / 12288897.0,
            (1425312.0 * c[0] + 8788810.0 * c[1] + 70074185.0 * c[2]) / 73733382.0};
}

Color3 xyzToLinearRgb(const Color3& c)
{
    return {3.241003275 * c[0] - 1.537398934 * c[1] - 0.498615861 * c[2],
            -0.969224334 * c[0] + 1.875930071 * c[1] + 0.041554224 * c[2],
            0.055639423 * c[0] - 0.204011202 * c[1] + 1.057148933 * c[2]};
}

double labF(double t)
{
    constexpr double delta = 6.0 / 29.0;
    return t > delta * delta * delta ? std::cbrt(t)
                                     : t / (3.0 * delta * delta) + 4.0 / 29.0;
}

/// A contrast-sensitivity filter (the paper's CSF): sum of up to two Gaussians
/// a * sqrt(pi / b) * exp(-pi^2 r^2 / b), r in degrees, normalised to sum 1.
struct CsfChannel {
    double a1, b1, a2, b2;
};
constexpr CsfChannel kCsfA = {1.0, 0.0047, 0.0, 1e-5};
constexpr CsfChannel kCsfRg = {1.0, 0.0053, 0.0, 1e-5};
constexpr CsfChannel kCsfBy = {34.1, 0.04, 13.5, 0.025};

/// Filters with one CSF. Each Gaussian term is separable; the 2D normalisation
/// (the sum over the (2r+1)^2 grid) becomes a weight per term.
Plane csfFilter(const Plane& in, const CsfChannel& csf, double ppd)
{
    // Radius from the widest Gaussian of all three channels, as the reference does.
    const int r = static_cast<int>(std::ceil(
        3.0 * std::sqrt(0.04 / (2.0 * std::numbers::pi * std::numbers::pi)) * ppd));
    const double pi2 = std::numbers::pi * std::numbers::pi;
    struct Term {
        double weight;
        std::vector<double> kernel;
    };
    std::vector<Term> terms;
    double total = 0.0;
    for (const auto& [a, b] : {std::pair{csf.a1, csf.b1}, std::pair{csf.a2, csf.b2}}) {
        if (a == 0.0) continue;
        std::vector<double> k(2 * r + 1);
        double sum = 0.0;
        for (int i = -r; i <= r; ++i) {
            const double d = i / ppd;
            k[i + r] = std::exp(-pi2 * d * d / b);
            sum += k[i + r];
        }
        for (double& v : k) v /= sum;
        const double weight = a * std::sqrt(std::numbers::pi / b) * sum * sum;
        total += weight;
        terms.push_back({weight, std::move(k)});
    }
    Plane out(in.width, in.height);
    for (const Term& t : terms) {
        const Plane f = correlateSeparable(in, t.kernel, t.kernel, Border::Replicate);
        for (std::size_t i = 0; i < out.values.size(); ++i)
            out.values[i] += (t.weight / total) * f.values[i];
    }
    return out;
}

/// The paper's feature filters: edge (first derivative of a Gaussian) or point
/// (second derivative) detector along x times a Gaussian along y, each sign normalised
/// to sum +-1. Returns the magnitude of the x and y responses.
Plane featureMagnitude(const Plane& y, double ppd, bool points)
{
    const double sd = 0.5 * 0.082 * ppd;
    const int r = static_cast<int>(std::ceil(3.0 * sd));
    std::vector<double> g(2 * r + 1), h(2 * r + 1);
    double gSum = 0.0, posSum = 0.0, negSum = 0.0;
    for (int i = -r; i <= r; ++i) {
        const double gi = std::exp(-(i * i) / (2.0 * sd * sd));
        const double hi = points ? (i * i / (sd * sd) - 1.0) * gi : -i * gi;
        g[i + r] = gi;
        h[i + r] = hi;
        gSum += gi;
        (hi > 0.0 ? posSum : negSum) += hi;
    }
    // The 2D weight h(x) g(y) splits its sign sums as (sum h+) (sum g): normalise each
    // factor.
    for (double& v : g) v /= gSum;
    for (double& v : h) v = v > 0.0 ? v / posSum : v < 0.0 ? v / -negSum : 0.0;
    const Plane fx = correlateSeparable(y, h, g, Border::Replicate);
    const Plane fy = correlateSeparable(y, g, h, Border::Replicate);
    Plane m(y.width, y.height);
    for (std::size_t i = 0; i < m.values.size(); ++i)
        m.values[i] = std::hypot(fx.values[i], fy.values[i]);
    return m;
}

/// srgbToLinear of an 8-bit display value b · (1/255) (what a PNG reads back as), from a
/// table; any other value computed. The same function on the same input: the same bits.
double srgbToLinearOf(double v)
{
    static const std::array<double, 256> table = [] {
        std::array<double, 256> t{};
        for (int b = 0; b < 256; ++b) t[b] = srgbToLinear(static_cast<double>(float(b) * (1.0f / 255.0f)));
        return t;
    }();
    const long b = std::lround(v * 255.0);
    if (b >= 0 && b <= 255 && static_cast<double>(float(b) * (1.0f / 255.0f)) == v) return table[size_t(b)];
    return srgbToLinear(v);
}

/// The three YCxCz planes of a display image.
std::array<Plane, 3> toYCxCz(const Image& rgb)
{
    std::array<Plane, 3> p = {Plane(rgb.width, rgb.height), Plane(rgb.width, rgb.height),
                              Plane(rgb.width, rgb.height)};
    tbb::parallel_for(0, rgb.height, [&](int y) {
        for (int x = 0; x < rgb.width; ++x) {
            Color3 c;
            for (int k = 0; k < 3; ++k) {
                const float v = rgb.at(x, y, k);
                c[k] = srgbToLinearOf(
                    std::isnan(v) ? 0.0 : std::clamp(static_cast<double>(v), 0.0, 1.0));
            }
            const Color3 o = linearRgbToYCxCz(c);
            for (int k = 0; k < 3; ++k) p[k].at(x, y) = o[k];
        }
    });
    return p;
}

/// CSF-filtered, gamut-clamped, Hunt-adjusted L*a*b* of one image.
std::array<Plane, 3> perceivedLab(const std::array<Plane, 3>& ycxcz, double ppd)
{
    const std::array<Plane, 3> f = {csfFilter(ycxcz[0], kCsfA, ppd),
                                    csfFilter(ycxcz[1], kCsfRg, ppd),
                                    csfFilter(ycxcz[2], kCsfBy, ppd)};
    std::array<Plane, 3> lab = f;
    tbb::parallel_for(0, f[0].height, [&](int y) {
        for (int x = 0; x < f[0].width; ++x) {
            Color3 rgb = yCxCzToLinearRgb({f[0].at(x, y), f[1].at(x, y), f[2].at(x, y)});
            for (double& v : rgb) v = std::clamp(v, 0.0, 1.0);
            const Color3 l = linearRgbToHuntLab(rgb);
            for (int k = 0; k < 3; ++k) lab[k].at(x, y) = l[k];
        }
    });
    return lab;
}

double hyab(const Color3& a, const Color3& b)
{
    return std::abs(a[0] - b[0]) + std::hypot(a[1] - b[1], a[2] - b[2]);
}

}  // namespace

double srgbToLinear(double v)
{
    return v > 0.04045 ? std::pow((v + 0.055) / 1.055, 2.4) : v / 12.92;
}

Color3 linearRgbToYCxCz(const Color3& rgb)
{
    const Color3 xyz = linearRgbToXyz(rgb);
    const double x = xyz[0] * kInvWhite[0], y = xyz[1] * kInvWhite[1],
                 z = xyz[2] * kInvWhite[2];
    return {116.0 * y - 16.0, 500.0 * (x - y), 200.0 * (y - z)};
}

Color3 yCxCzToLinearRgb(const Color3& ycxcz)
{
    const double y = (ycxcz[0] + 16.0) / 116.0;
    const double x = y + ycxcz[1] / 500.0;
    const double z = y - ycxcz[2] / 200.0;
    return xyzToLinearRgb({x * kWhite[0], y * kWhite[1], z * kWhite[2]});
}

Color3 linearRgbToHuntLab(const Color3& rgb)
{
    const Color3 xyz = linearRgbToXyz(rgb);
    const double fx = labF(xyz[0] * kInvWhite[0]);
    const double fy = labF(xyz[1] * kInvWhite[1]);
    const double fz = labF(xyz[2] * kInvWhite[2]);
    const double l = 116.0 * fy - 16.0;
    return {l, 0.01 * l * 500.0 * (fx - fy), 0.01 * l * 200.0 * (fy - fz)};
}

double flipMaxHyab()
{
    return hyab(linearRgbToHuntLab({0.0, 1.0, 0.0}), linearRgbToHuntLab({0.0, 0.0, 1.0}));
}

namespace {

/// The feature pipeline's input: the achromatic channel normalised to [0, 1].
Plane normalisedY(const Plane& y)
{
    Plane n = y;
    for (double& v : n.values) v = (v + 16.0) / 116.0;
    return n;
}

}  // namespace

FlipReference prepareFlip(const Image& reference, double pixelsPerDegree)
{
    if (!std::isfinite(pixelsPerDegree) || pixelsPerDegree <= 0.0) {
        throw ValueError("FLIP pixels per degree must be finite and > 0, got " +
                         std::to_string(pixelsPerDegree));
    }
    FlipReference r;
    r.width = reference.width;
    r.height = reference.height;
    r.pixelsPerDegree = pixelsPerDegree;
    const std::array<Plane, 3> opp = toYCxCz(toRgb(reference));
    r.lab = perceivedLab(opp, pixelsPerDegree);
    const Plane y = normalisedY(opp[0]);
    r.edges = featureMagnitude(y, pixelsPerDegree, false);
    r.points = featureMagnitude(y, pixelsPerDegree, true);
    return r;
}

FlipResult flip(const Image& reference, const Image& test, double pixelsPerDegree)
{
    requireSameSize(reference, test);
    return flip(prepareFlip(reference, pixelsPerDegree), test);
}

FlipResult flip(const FlipReference& ref, const Image& test)
{
    if (ref.width != test.width || ref.height != test.height)
        throw ValueError("images differ in size: " + std::to_string(ref.width) + "x" + std::to_string(ref.height) +
                         " and " + std::to_string(test.width) + "x" + std::to_string(test.height));
    const double ppd = ref.pixelsPerDegree;
    const std::array<Plane, 3> testOpp = toYCxCz(toRgb(test));

    // Colour pipeline.
    const std::array<Plane, 3>& refLab = ref.lab;
    const std::array<Plane, 3> testLab = perceivedLab(testOpp, ppd);
    const double cmax = std::pow(flipMaxHyab(), kQc);
    const double pccmax = kPc * cmax;

    // Feature pipeline on the normalised achromatic channel.
    const Plane testY = normalisedY(testOpp[0]);
    const Plane& refEdges = ref.edges;
    const Plane testEdges = featureMagnitude(testY, ppd, false);
    const Plane& refPoints = ref.points;
    const Plane testPoints = featureMagnitude(testY, ppd, true);

    Plane error(test.width, test.height);
    tbb::parallel_for(0, error.height, [&](int y) {
        for (int x = 0; x < error.width; ++x) {
            const double dc = std::pow(
                hyab({refLab[0].at(x, y), refLab[1].at(x, y), refLab[2].at(x, y)},
                     {testLab[0].at(x, y), testLab[1].at(x, y), testLab[2].at(x, y)}),
                kQc);
            // Redistribution: [0, p_c cmax) -> [0, p_t), the rest -> [p_t, 1].
            const double ec = dc < pccmax
                                  ? (kPt / pccmax) * dc
                                  : kPt + ((dc - pccmax) / (cmax - pccmax)) * (1.0 - kPt);
            const double df =
                std::max(std::abs(refEdges.at(x, y) - testEdges.at(x, y)),
                         std::abs(testPoints.at(x, y) - refPoints.at(x, y)));
            const double ef = std::pow(df / std::numbers::sqrt2, kQf);
            error.at(x, y) = std::pow(ec, 1.0 - ef);
        }
    });

    FlipResult result;
    result.mean = croppedMean(error, 0);
    result.errorMap = Image(error.width, error.height, 1);
    for (std::size_t i = 0; i < error.values.size(); ++i)
        result.errorMap.pixels[i] = static_cast<float>(error.values[i]);
    return result;
}

}  // namespace ibatm
