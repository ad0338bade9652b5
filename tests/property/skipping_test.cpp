// Empty-space skipping and early termination (MODEL.md §8) change no image: skipping
// on equals skipping off to kSkipTolerance, for every mode and measure, on volumes
// with empty space around a noisy object, random orbit cameras and random weights;
// and the skips really happen (fewer samples evaluated).
#include "common/test_volumes.h"
#include "core/renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ibatm {
namespace {

constexpr double kSkipTolerance = 1e-6;

/// Zero everywhere but a noisy ball, a constant slab and a thin bright shell: empty
/// cells, constant non-zero cells and cells that must be sampled.
Volume objectInEmptySpace(uint32_t seed, std::array<int64_t, 3> dims)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<float> noise(size_t(dims[0] * dims[1] * dims[2]));
    for (auto& v : noise) v = u(rng);
    const double cx = 0.5 * double(dims[0] - 1), cy = 0.45 * double(dims[1] - 1), cz = 0.55 * double(dims[2] - 1);
    const double r = 0.3 * double(std::min({dims[0], dims[1], dims[2]}));
    return test::makeVolume(
        dims,
        [&](int64_t i, int64_t j, int64_t k) {
            const double d = std::sqrt((i - cx) * (i - cx) + (j - cy) * (j - cy) + (k - cz) * (k - cz));
            if (d < r) return noise[size_t(i + dims[0] * (j + dims[1] * k))];
            if (d < r + 1.5) return 1.0f;                // a thin bright shell
            if (k >= dims[2] - 6 && i < dims[0] / 3) return 0.35f;  // a constant slab
            return 0.0f;
        },
        {1, 1, 1}, std::array<double, 2>{0.0, 1.0});
}

RenderSettings randomOrbit(std::mt19937& rng, Mode mode)
{
    auto uni = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
    RenderSettings s;
    s.compositing.mode = mode;
    s.camera.type = CameraSettings::Type::Orbit;
    s.camera.azimuth = uni(0, 360);
    s.camera.elevation = uni(-70, 70);
    s.camera.perspective = uni(0, 1) < 0.3;
    s.camera.width = s.camera.height = 40;
    s.sampling.step = uni(0.4, 1.3);
    s.transfer.opacityScale = uni(0.05, 1.5);
    s.shading.enabled = uni(0, 1) < 0.5;
    return s;
}

double maxDifference(const Image& a, const Image& b)
{
    double worst = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        worst = std::max(worst, double(std::abs(a.pixels[i] - b.pixels[i])));
    return worst;
}

struct Comparison {
    double error;
    int64_t evaluatedOn, evaluatedOff;
};

Comparison compareSkipping(Volume& vol, RenderSettings s)
{
    s.skipping = false;
    const RenderResult off = render(vol, s);
    s.skipping = true;
    const RenderResult on = render(vol, s);
    EXPECT_EQ(on.stats.samplesNominal, off.stats.samplesNominal);
    return {maxDifference(on.image, off.image), on.stats.samplesEvaluated, off.stats.samplesEvaluated};
}

/// Every built-in measure's name, then "mixed" (all of them at once).
std::vector<std::string> measureSets()
{
    std::vector<std::string> names = builtinMeasureRegistry().names();
    names.push_back("mixed");
    return names;
}

/// Adds the measure `set` names (or all, for "mixed") with random weights (depth 80).
void addMeasures(RenderSettings& s, const std::string& set, std::mt19937& rng)
{
    ParamDict none(YAML::Node(YAML::NodeType::Map), nullptr);
    const MeasureRegistry& reg = builtinMeasureRegistry();
    for (const auto& m : reg.names()) {
        if (set != "mixed" && m != set) continue;
        const double w = m == "depth" ? 80.0 : std::uniform_real_distribution<double>(0.2, 2.0)(rng);
        s.compositing.measures.push_back({reg.create(m, none), w});
    }
}

TEST(Skipping, EveryModeMatchesRenderingEverySample)
{
    std::mt19937 rng(17);
    for (uint32_t seed = 1; seed <= 6; ++seed) {
        Volume vol = objectInEmptySpace(seed, {30 + int64_t(seed), 27, 33});
        for (size_t m = 0; m < modeNames().size(); ++m) {
            RenderSettings s = randomOrbit(rng, Mode(m));
            s.compositing.gamma = -0.5;
            const Comparison c = compareSkipping(vol, s);
            EXPECT_LE(c.error, kSkipTolerance) << modeNames()[m] << " seed " << seed;
        }
    }
}

TEST(Skipping, EveryMeasureAloneAndMixedMatches)
{
    std::mt19937 rng(23);
    for (uint32_t seed = 1; seed <= 4; ++seed) {
        Volume vol = objectInEmptySpace(seed + 10, {34, 29, 31});
        for (const auto& name : measureSets()) {
            RenderSettings s = randomOrbit(rng, Mode::Ibatm);
            addMeasures(s, name, rng);
            const Comparison c = compareSkipping(vol, s);
            EXPECT_LE(c.error, kSkipTolerance) << name << " seed " << seed;
        }
    }
}

TEST(Skipping, LeadingAndTrailingEmptySpaceIsSkipped)
{
    // Rays cross empty space before and after the object: dvr and the max measures
    // skip it, and early termination stops rays in the opaque ball.
    Volume vol = objectInEmptySpace(3, {128, 128, 128});  // several 32-voxel cells (walkLevel)
    std::mt19937 rng(5);
    for (const char* measure : {"", "max_intensity", "max_gradient"}) {
        RenderSettings s = randomOrbit(rng, *measure ? Mode::Ibatm : Mode::Dvr);
        s.transfer.opacityScale = 1.0;
        if (*measure) {
            ParamDict none(YAML::Node(YAML::NodeType::Map), nullptr);
            s.compositing.measures.push_back({builtinMeasureRegistry().create(measure, none), 1.0});
        }
        const Comparison c = compareSkipping(vol, s);
        EXPECT_LE(c.error, kSkipTolerance) << measure;
        // The ball fills about a third of the box: at least a fifth of the samples go.
        EXPECT_LT(double(c.evaluatedOn), 0.8 * double(c.evaluatedOff)) << measure << ": too little skipped";
        RecordProperty(std::string("evaluated_share_") + (*measure ? measure : "dvr"),
                       std::to_string(double(c.evaluatedOn) / double(c.evaluatedOff)));
    }
}

/// objectInEmptySpace(9, …) in a box with three times its size of zeros around it.
Volume paddedObject()
{
    const std::array<int64_t, 3> inner{20, 18, 22};
    Volume object = objectInEmptySpace(9, inner);
    const std::array<int64_t, 3> dims{64, 60, 68};
    const int64_t o[3] = {22, 21, 23};
    const auto v = object.dense->normalisedValues();
    return test::makeVolume(
        dims,
        [&](int64_t i, int64_t j, int64_t k) {
            const int64_t a = i - o[0], b = j - o[1], c = k - o[2];
            if (a < 0 || b < 0 || c < 0 || a >= inner[0] || b >= inner[1] || c >= inner[2]) return 0.0f;
            return v[size_t(a + inner[0] * (b + inner[1] * c))];
        },
        {1, 1, 1}, std::array<double, 2>{0.0, 1.0});
}

TEST(Skipping, RaysAreClippedToTheCellsThatMatter)
{
    // dvr clips rays to the cells that are not transparent, mip and minip to those not
    // all 0 (folding in one 0); every mode still matches, and the padding is not sampled.
    Volume padded = paddedObject();
    std::mt19937 rng(31);
    for (size_t m = 0; m < modeNames().size(); ++m) {
        for (int view = 0; view < 3; ++view) {
            RenderSettings s = randomOrbit(rng, Mode(m));
            s.camera.zoom = 1.0;  // the whole padded box in view: most rays miss the object
            const Comparison c = compareSkipping(padded, s);
            EXPECT_LE(c.error, kSkipTolerance) << modeNames()[m] << " view " << view;
            const Mode mode = Mode(m);
            if (mode == Mode::Dvr || mode == Mode::Mip || mode == Mode::Minip) {
                EXPECT_LT(double(c.evaluatedOn), 0.5 * double(c.evaluatedOff)) << modeNames()[m] << " view " << view;
            }
        }
    }
}

TEST(Skipping, MeasuresCrossTheEmptyEndsOfRaysAtOnce)
{
    // ibatm crosses the samples before and after the box of the cells that are not empty
    // in one step where every measure can (Measure::skip); each measure alone and all of
    // them still match, including those that refuse (intensity_difference after the
    // object, depth), and with the max measures the padding is not sampled.
    Volume padded = paddedObject();
    std::mt19937 rng(41);
    for (const auto& name : measureSets()) {
        for (int view = 0; view < 2; ++view) {
            RenderSettings s = randomOrbit(rng, Mode::Ibatm);
            s.camera.zoom = 1.0;
            addMeasures(s, name, rng);
            const Comparison c = compareSkipping(padded, s);
            EXPECT_LE(c.error, kSkipTolerance) << name << " view " << view;
            if (name == "max_intensity" || name == "max_gradient") {
                EXPECT_LT(double(c.evaluatedOn), 0.5 * double(c.evaluatedOff)) << name << " view " << view;
            }
        }
    }
}

TEST(Skipping, MipSkipsWhatCannotRaiseTheMaximum)
{
    Volume vol = objectInEmptySpace(4, {40, 40, 40});
    std::mt19937 rng(8);
    const Comparison c = compareSkipping(vol, randomOrbit(rng, Mode::Mip));
    EXPECT_EQ(c.error, 0.0);  // MIP skipping is exact to the bit
    EXPECT_LT(c.evaluatedOn, c.evaluatedOff);
}

}  // namespace
}  // namespace ibatm
