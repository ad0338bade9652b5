// Closed forms of the model (SPEC §4, MODEL.md §5) that any correct renderer meets,
// checked on both render paths.
#include "common/test_volumes.h"
#include "core/camera.h"
#include "core/renderer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ibatm {
namespace {

constexpr double kFloatTolerance = 2e-6;   // fast path: float accumulation over ≤ 64 samples
constexpr double kDoubleTolerance = 1e-7;  // reference path: double, output rounded to float

using test::axisSettings;
using test::makeRandomVolume;
using test::makeVolume;

/// One of the two render paths, through render() so gradients are computed as needed.
struct Path {
    const char* name;
    Precision precision;
    double tolerance;
    RenderResult render(Volume& vol, RenderSettings settings) const
    {
        settings.precision = precision;
        return ibatm::render(vol, settings);
    }
};
const Path kPaths[] = {{"fast", Precision::Float, kFloatTolerance},
                       {"reference", Precision::Double, kDoubleTolerance}};

TEST(ClosedForms, AxisMipIsTheColumnMaximum)
{
    Volume vol = makeRandomVolume(7, {9, 6, 5});
    const auto& d = vol.geometry().dims;
    for (const Path& path : kPaths) {
        for (int axis = 0; axis < 3; ++axis) {
            for (const int sign : {+1, -1}) {
                const RenderResult r = path.render(vol, axisSettings(Mode::Mip, {}, axis, sign));
                const int u = axis == 0 ? 1 : 0, v = axis == 2 ? 1 : 2;
                ASSERT_EQ(r.image.width, d[u]);
                ASSERT_EQ(r.image.height, d[v]);
                for (int y = 0; y < r.image.height; ++y)
                    for (int x = 0; x < r.image.width; ++x) {
                        double best = 0;
                        for (int64_t t = 0; t < d[axis]; ++t) {
                            int64_t idx[3];
                            idx[u] = x;
                            idx[v] = d[v] - 1 - y;  // highest index on the top row
                            idx[axis] = t;
                            best = std::max(best, vol.dense->valueDouble(idx[0], idx[1], idx[2]));
                        }
                        EXPECT_NEAR(r.image.at(x, y, 0), best, path.tolerance) << path.name;
                        EXPECT_EQ(r.image.at(x, y, 3), 1.0f);
                    }
            }
        }
    }
}

TEST(ClosedForms, UniformSlabUnderDvr)
{
    // s = 0.3 everywhere, n = 7 samples per column: α = 1 − (1 − a)^n and c = s·α.
    const double s = 0.3, scale = 0.9, a = s * scale;
    Volume vol = makeVolume({4, 3, 7}, [&](int64_t, int64_t, int64_t) { return float(s); }, {1, 1, 1},
                            std::array<double, 2>{0.0, 1.0});
    RenderSettings settings = axisSettings(Mode::Dvr);
    settings.transfer.opacityScale = scale;
    const double alpha = 1 - std::pow(1 - a, 7);
    for (const Path& path : kPaths) {
        const RenderResult r = path.render(vol, settings);
        for (size_t p = 0; p < r.image.pixels.size(); p += 4) {
            EXPECT_NEAR(r.image.pixels[p + 3], alpha, path.tolerance) << path.name;
            EXPECT_NEAR(r.image.pixels[p + 0], s * alpha, path.tolerance) << path.name;
        }
    }
}

TEST(ClosedForms, SamplesBetweenVoxelsOfOneAreOpaque)
{
    // Two planes of voxels at 1 (x = 15, 16) in a volume of 0: every sample between them
    // interpolates to 1, which trilinear rounding can make 1 + 1 ulp in either path. With
    // opacity_scale 1 such a sample has α_src = 1 — the default threshold window must not
    // drop it — so every ray that crosses the slab (an x-step < 1 puts a sample in it)
    // ends with α = 1.
    Volume vol = makeVolume({32, 24, 20}, [](int64_t i, int64_t, int64_t) { return i == 15 || i == 16 ? 1.0f : 0.0f; });
    RenderSettings settings;
    settings.camera.type = CameraSettings::Type::Orbit;
    settings.camera.azimuth = 17, settings.camera.elevation = 11;
    settings.camera.width = settings.camera.height = 64;
    settings.sampling.step = 0.9;
    settings.compositing.mode = Mode::Dvr;
    const auto camera = makeCamera(settings.camera, settings.sampling, vol.geometry());
    int crossing = 0;
    for (const Path& path : kPaths) {
        const RenderResult r = path.render(vol, settings);
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) {
                const RaySamples ray = camera->ray(x, y);
                bool crosses = false;
                for (int64_t k = 0; k < ray.count && !crosses; ++k) {
                    const auto p = ray.position(double(k));
                    crosses = p[0] > 15.0 && p[0] < 16.0 && p[1] > 0 && p[1] < 23 && p[2] > 0 && p[2] < 19;
                }
                if (!crosses) continue;
                ++crossing;
                EXPECT_NEAR(r.image.at(x, y, 3), 1.0, 1e-6) << path.name << " pixel " << x << ", " << y;
            }
    }
    EXPECT_GT(crossing, 1000);
}

TEST(ClosedForms, OpacityCorrectionKeepsTheSlabAlpha)
{
    // An orbit ray straight down z through a uniform slab: with step 1/4 there are four
    // times the samples, each with a' = 1 − (1 − a)^(1/4), so α is unchanged.
    const double s = 0.5, scale = 0.05;
    Volume vol = makeVolume({5, 5, 33}, [&](int64_t, int64_t, int64_t) { return float(s); }, {1, 1, 1},
                            std::array<double, 2>{0.0, 1.0});
    for (const double step : {1.0, 0.25}) {
        RenderSettings settings = axisSettings(Mode::Dvr);
        settings.camera.type = CameraSettings::Type::Orbit;
        settings.camera.elevation = 90;
        settings.camera.width = settings.camera.height = 3;
        settings.camera.zoom = 8;
        settings.sampling.step = step;
        settings.sampling.offset = 0;
        settings.transfer.opacityScale = scale;
        for (const Path& path : kPaths) {
            const RenderResult r = path.render(vol, settings);
            const float* px = &r.image.pixels[(1 * 3 + 1) * 4];  // centre pixel
            const double n = 32.0 / step + 1;                  // samples from z = 0 to 32
            const double aPrime = 1 - std::pow(1 - s * scale, step);
            EXPECT_NEAR(px[3], 1 - std::pow(1 - aPrime, n), 1e-5) << path.name << " step " << step;
        }
    }
}

TEST(ClosedForms, DepthMeasureOnAUniformSlab)
{
    // β = 1 − w·Δ/L at every sample but the first, so α follows α ← r·α + a with
    // r = β(1 − a): α_N = a(1 − r^N)/(1 − r); colour adds (1 − β·α_{i−1})·a·s.
    const double s = 0.6, w = 4.0;  // w·Δ/L ≈ 0.21, so β needs no clamp
    const std::array<int64_t, 3> dims{3, 3, 20};
    Volume vol = makeVolume(dims, [&](int64_t, int64_t, int64_t) { return float(s); }, {1, 1, 1},
                            std::array<double, 2>{0.0, 1.0});
    const double a = s, stepOverL = 1.0 / vol.geometry().diagonal(), beta = 1 - w * stepOverL;
    const double r = beta * (1 - a);
    double alpha = 0, colour = 0;
    for (int i = 0; i < 20; ++i) {
        const double b = i == 0 ? 1.0 : beta;
        colour += (1 - b * alpha) * a * s;
        alpha = a * (1 - std::pow(r, i + 1)) / (1 - r);
    }
    for (const Path& path : kPaths) {
        const RenderResult res = path.render(vol, axisSettings(Mode::Ibatm, {{"depth", w}}));
        EXPECT_NEAR(res.image.pixels[3], alpha, path.tolerance) << path.name;
        EXPECT_NEAR(res.image.pixels[0], colour, path.tolerance) << path.name;
    }
}

TEST(ClosedForms, MidaEndpointsAreDvrAndMip)
{
    Volume vol = makeRandomVolume(11, {8, 7, 12});
    for (const Path& path : kPaths) {
        RenderSettings dvr = axisSettings(Mode::Dvr);
        dvr.skipping = false;  // early termination would differ by ≤ 1e-6
        RenderSettings midaLow = axisSettings(Mode::Mida);
        midaLow.compositing.gamma = -1;
        EXPECT_EQ(path.render(vol, midaLow).image.pixels, path.render(vol, dvr).image.pixels) << path.name;

        const auto mip = path.render(vol, axisSettings(Mode::Mip)).image.pixels;
        for (const MidaBlend blend : {MidaBlend::Post, MidaBlend::InLoop}) {
            RenderSettings midaHigh = axisSettings(Mode::Mida);
            midaHigh.compositing.gamma = 1;
            midaHigh.compositing.midaBlend = blend;
            EXPECT_EQ(path.render(vol, midaHigh).image.pixels, mip) << path.name;
        }
    }
}

TEST(ClosedForms, MidaBlendsDifferInsideTheLoop)
{
    // The post blend of Bruckner & Gröller and Voreen's in-loop blend agree at γ = 0 and 1
    // (above) but not in between: show by how much on a random volume.
    Volume vol = makeRandomVolume(5, {10, 10, 24});
    RenderSettings post = axisSettings(Mode::Mida), inLoop = post;
    post.compositing.gamma = inLoop.compositing.gamma = 0.5;
    inLoop.compositing.midaBlend = MidaBlend::InLoop;
    const auto a = render(vol, post).image.pixels, b = render(vol, inLoop).image.pixels;
    double worst = 0;
    for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, double(std::abs(a[i] - b[i])));
    EXPECT_GT(worst, 1e-2) << "the two blends should differ visibly at γ = 0.5";
    RecordProperty("max_abs_difference_post_vs_in_loop", std::to_string(worst));
}

TEST(ClosedForms, LinearRampHasUnitNormalisedGradient)
{
    Volume vol = makeVolume({6, 5, 4}, [](int64_t i, int64_t, int64_t) { return float(i); });
    for (const Path& path : kPaths) {
        const RenderResult r = path.render(vol, axisSettings(Mode::Mgmp));
        for (size_t p = 0; p < r.image.pixels.size(); p += 4) EXPECT_NEAR(r.image.pixels[p], 1.0, path.tolerance);
    }
}

TEST(ClosedForms, AxisAverageIsTheColumnMean)
{
    Volume vol = makeRandomVolume(3, {5, 4, 9});
    for (const Path& path : kPaths) {
        const RenderResult r = path.render(vol, axisSettings(Mode::Average, {}, 2, -1));
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 5; ++x) {
                double sum = 0;
                for (int k = 0; k < 9; ++k) sum += vol.dense->valueDouble(x, 3 - y, k);
                EXPECT_NEAR(r.image.at(x, y, 1), sum / 9, path.tolerance) << path.name;
            }
    }
}

TEST(ClosedForms, MeasuresSeeNothingOnAConstantVolume)
{
    // Every δ but depth's is 0 on constant data, so ibatm gives the dvr image.
    Volume vol = makeVolume({4, 4, 10}, [](int64_t, int64_t, int64_t) { return 0.4f; }, {1, 1, 1},
                            std::array<double, 2>{0.0, 1.0});
    RenderSettings dvr = axisSettings(Mode::Dvr);
    dvr.skipping = false;
    const auto want = render(vol, dvr).image.pixels;
    for (const char* m : {"max_intensity", "max_gradient", "gradient_increase", "intensity_increase",
                          "intensity_difference"})
        EXPECT_EQ(render(vol, axisSettings(Mode::Ibatm, {{m, 3.0}})).image.pixels, want) << m;
}

}  // namespace
}  // namespace ibatm
