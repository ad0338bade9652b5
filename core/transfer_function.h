/// @file transfer_function.h
/// @brief Classification: value → colour and opacity, thresholds, shading (SPEC §3).
///
/// Templated on the scalar type so the fast path (float) and the reference path
/// (double) run the same formulas; the tests bound their difference.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace ibatm {

struct TransferFunction {
    /// Control points [value, r, g, b, a], sorted by value; empty = the grey ramp.
    std::vector<std::array<double, 5>> points;
    double opacityScale = 1.0;
    double intensityLo = 0, intensityHi = 1;  ///< inclusive thresholds on s
    double gradientLo = 0, gradientHi = 1;    ///< inclusive thresholds on g

    bool isRamp() const { return points.empty(); }
    /// Whether the gradient threshold can cut anything (g ∈ [0, 1] always).
    bool cutsGradient() const { return gradientLo > 0.0 || gradientHi < 1.0; }
    bool cutsIntensity() const { return intensityLo > 0.0 || intensityHi < 1.0; }

    /// Unpremultiplied colour and opacity at s, before thresholds and step correction.
    template <class Real>
    void classify(Real s, Real rgb[3], Real& a) const
    {
        if (points.empty()) {
            rgb[0] = rgb[1] = rgb[2] = s;
            a = std::clamp(s * Real(opacityScale), Real(0), Real(1));
            return;
        }
        const auto it = std::lower_bound(points.begin(), points.end(), double(s),
                                         [](const std::array<double, 5>& p, double v) { return p[0] < v; });
        Real c[4];
        if (it == points.begin() || it == points.end()) {
            const auto& p = it == points.end() ? points.back() : points.front();
            for (int k = 0; k < 4; ++k) c[k] = Real(p[k + 1]);
        } else {
            const auto& p1 = *it;
            const auto& p0 = *(it - 1);
            const Real w = p1[0] > p0[0] ? (s - Real(p0[0])) / Real(p1[0] - p0[0]) : Real(1);
            for (int k = 0; k < 4; ++k) c[k] = Real(p0[k + 1]) + w * (Real(p1[k + 1]) - Real(p0[k + 1]));
        }
        rgb[0] = c[0];
        rgb[1] = c[1];
        rgb[2] = c[2];
        a = std::clamp(c[3] * Real(opacityScale), Real(0), Real(1));
    }

    /// The largest opacity (before thresholds) over s ∈ [lo, hi].
    double maxOpacity(double lo, double hi) const
    {
        if (points.empty()) return std::clamp(std::max(hi, 0.0) * opacityScale, 0.0, 1.0);
        double a = 0;
        auto at = [&](double s) {
            double rgb[3], alpha;
            classify(s, rgb, alpha);
            a = std::max(a, alpha);
        };
        at(lo);
        at(hi);
        for (const auto& p : points)
            if (p[0] > lo && p[0] < hi) at(p[0]);
        return a;
    }

    /// The thresholds as applied (inclusive), where a bound at an end of [0, 1] is ±∞:
    /// it cuts nothing, not even a sample that interpolation rounds past the data range
    /// (s = 1 + 2^-52 between voxels of 1, which a bound of 1 would drop).
    struct Window {
        double sLo, sHi, gLo, gHi;
    };
    Window thresholdWindow() const
    {
        constexpr double inf = std::numeric_limits<double>::infinity();
        return {intensityLo > 0.0 ? intensityLo : -inf, intensityHi < 1.0 ? intensityHi : inf,
                gradientLo > 0.0 ? gradientLo : -inf, gradientHi < 1.0 ? gradientHi : inf};
    }

    template <class Real>
    bool passesThresholds(Real s, Real g) const
    {
        const Window w = thresholdWindow();
        return s >= Real(w.sLo) && s <= Real(w.sHi) && g >= Real(w.gLo) && g <= Real(w.gHi);
    }
};

/// Blinn–Phong with a headlight (MODEL.md §4).
struct Shading {
    bool enabled = false;
    double ambient = 0.3, diffuse = 0.7, specular = 0.2, shininess = 20;

    /// Shades `rgb` in place. `normal` is ∇s (any scale), `light` the unit vector to the eye.
    template <class Real>
    void apply(Real rgb[3], const Real normal[3], const Real light[3]) const
    {
        const Real n2 = normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2];
        Real lambert = 1, spec = 0;
        if (n2 > Real(0)) {
            const Real dot = (normal[0] * light[0] + normal[1] * light[1] + normal[2] * light[2]);
            lambert = std::min(Real(1), std::abs(dot) / std::sqrt(n2));
            spec = Real(specular) * std::pow(lambert, Real(shininess));
        }
        const Real k = Real(ambient) + Real(diffuse) * lambert;
        for (int c = 0; c < 3; ++c) rgb[c] = rgb[c] * k + spec;
    }
};

/// Opacity correction a' = 1 − (1 − a)^(Δ/Δ0) (SPEC §3); exact identity at exponent 1.
template <class Real>
inline Real correctOpacity(Real a, Real exponent)
{
    if (exponent == Real(1)) return a;
    if (a >= Real(1)) return Real(1);
    return Real(1) - std::pow(Real(1) - a, exponent);
}

}  // namespace ibatm
