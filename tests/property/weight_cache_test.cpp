// WeightCache (core/weight_cache.h): a frame recorded once and composited for other
// weights is render()'s frame of those weights within kTolerance (rounding of the
// reassociated sums and early termination), over random volumes, views, shading, colour
// and grey transfer functions, steps, skipping on and off, and weights from 0 to past the
// float range on any subset of the recorded measures; and it serves only such frames.
#include "common/test_volumes.h"
#include "core/weight_cache.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace ibatm {
namespace {

/// |a − b| ≤ kTolerance·(1 + |b|): colour accumulates past 1 in ibatm.
constexpr double kTolerance = 1e-6;

double uni(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

/// A noisy ball with a bright shell in empty space (skipping, rises, saturation), or noise.
Volume ballVolume(uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int64_t> size(20, 40);
    const std::array<int64_t, 3> dims{size(rng), size(rng), size(rng)};
    if (seed % 4 == 0) return test::makeRandomVolume(seed, dims);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const double r = 0.3 * double(std::min({dims[0], dims[1], dims[2]}));
    return test::makeVolume(
        dims,
        [&](int64_t i, int64_t j, int64_t k) {
            const double x = i - 0.5 * double(dims[0] - 1), y = j - 0.45 * double(dims[1] - 1),
                         z = k - 0.55 * double(dims[2] - 1);
            const double d = std::sqrt(x * x + y * y + z * z);
            return d < r ? u(rng) : d < r + 1.5 ? 1.0f : 0.0f;
        },
        {1, 1, 1}, std::array<double, 2>{0.0, 1.0});
}

RenderSettings randomView(std::mt19937& rng)
{
    RenderSettings s;
    test::randomOrbitView(rng, s);
    s.transfer.opacityScale = uni(rng, 0, 1) < 0.2 ? 1e3 : uni(rng, 0.05, 1.5);
    if (uni(rng, 0, 1) < 0.4)
        s.transfer.points = {{0.0, 0, 0, 0, 0}, {0.3, 1, 0.2, 0, 0.1}, {0.6, 0.1, 1, 0.3, 0.6}, {1.0, 0.2, 0.3, 1, 1}};
    if (uni(rng, 0, 1) < 0.2) s.transfer.gradientLo = 0.05;
    s.shading.enabled = uni(rng, 0, 1) < 0.4;
    s.skipping = uni(rng, 0, 1) < 0.7;
    s.compositing.mode = Mode::Ibatm;
    return s;
}

/// 1–4 built-in measures, each with weight 1 (recording does not depend on weights).
std::vector<ActiveMeasure> randomMeasures(std::mt19937& rng)
{
    ParamDict none(YAML::Node(YAML::NodeType::Map), nullptr);
    const MeasureRegistry& reg = builtinMeasureRegistry();
    std::vector<std::string> names = reg.names();
    std::shuffle(names.begin(), names.end(), rng);
    names.resize(size_t(uni(rng, 1, 4.99)));
    std::vector<ActiveMeasure> out;
    for (const auto& n : names) out.push_back({reg.create(n, none), 1.0});
    return out;
}

double weightFor(const std::string& name, std::mt19937& rng)
{
    const double pick = uni(rng, 0, 1);
    return pick < 0.15 ? 1e30 : pick < 0.2 ? 1e300 : pick < 0.25 ? 1e-30 : name == "depth" ? uni(rng, 0, 100) : uni(rng, 0, 3);
}

double maxRelativeError(const Image& a, const Image& b)
{
    if (a.pixels.size() != b.pixels.size()) return std::numeric_limits<double>::infinity();
    double worst = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        if (!std::isfinite(a.pixels[i])) return std::numeric_limits<double>::infinity();
        worst = std::max(worst, std::abs(double(a.pixels[i]) - b.pixels[i]) / (1.0 + std::abs(double(b.pixels[i]))));
    }
    return worst;
}

TEST(WeightCache, CompositeEqualsRenderOfTheWeights)
{
    std::mt19937 rng(2026);
    int frames = 0;
    double worst = 0;
    for (uint32_t seed = 1; seed <= 24; ++seed) {
        Volume vol = ballVolume(seed);
        RenderSettings base = randomView(rng);
        base.compositing.measures = randomMeasures(rng);
        ASSERT_TRUE(WeightCache::recordable(base));
        const std::optional<WeightCache> cache = WeightCache::record(vol, base, uint64_t(1) << 30);
        ASSERT_TRUE(cache) << "seed " << seed;
        EXPECT_GT(cache->runs(), 0);
        for (int trial = 0; trial < 6; ++trial) {
            RenderSettings s = base;
            s.compositing.measures.clear();
            for (const auto& m : base.compositing.measures)  // any subset, some weights 0
                if (uni(rng, 0, 1) < 0.75)
                    s.compositing.measures.push_back({m.measure, uni(rng, 0, 1) < 0.1 ? 0.0 : weightFor(m.measure->info().name, rng)});
            ASSERT_TRUE(cache->serves(s));
            const RenderResult fast = cache->composite(s);
            const RenderResult exact = render(vol, s);
            const double e = maxRelativeError(fast.image, exact.image);
            EXPECT_LE(e, kTolerance) << "seed " << seed << " trial " << trial << " measures "
                                     << s.compositing.measures.size() << (s.skipping ? " skipping" : "")
                                     << (s.shading.enabled ? " shaded" : "");
            worst = std::max(worst, e);
            ++frames;
        }
    }
    EXPECT_EQ(frames, 24 * 6);
    std::printf("worst relative difference over %d frames: %.3g\n", frames, worst);
}

TEST(WeightCache, ServesOnlyTheRecordedFrame)
{
    std::mt19937 rng(5);
    Volume vol = ballVolume(2);
    RenderSettings base = randomView(rng);
    ParamDict none(YAML::Node(YAML::NodeType::Map), nullptr);
    const MeasureRegistry& reg = builtinMeasureRegistry();
    base.compositing.measures = {{reg.create("max_intensity", none), 1.0}};
    const std::optional<WeightCache> cache = WeightCache::record(vol, base, uint64_t(1) << 30);
    ASSERT_TRUE(cache);
    EXPECT_TRUE(cache->serves(base));
    RenderSettings s = base;
    s.compositing.measures[0].weight = 7;
    s.tonemap.brightness = 3;  // changes no bit of the HDR frame
    EXPECT_TRUE(cache->serves(s));
    s = base;
    s.compositing.measures.push_back({reg.create("max_gradient", none), 1.0});
    EXPECT_FALSE(cache->serves(s)) << "a measure it did not record";
    s = base;
    s.camera.azimuth += 1;
    EXPECT_FALSE(cache->serves(s));
    s = base;
    s.transfer.opacityScale *= 2;
    EXPECT_FALSE(cache->serves(s));
    s = base;
    s.sampling.step *= 0.5;
    EXPECT_FALSE(cache->serves(s));
    s = base;
    s.compositing.mode = Mode::Mida;
    EXPECT_FALSE(cache->serves(s));
    s = base;
    s.precision = Precision::Double;
    EXPECT_FALSE(cache->serves(s));
    // Too little room, or a cancelled render: no cache.
    EXPECT_FALSE(WeightCache::record(vol, base, 16));
    std::atomic<uint64_t> generation{1};
    s = base;
    s.cancel = {&generation, 0};
    EXPECT_FALSE(WeightCache::record(vol, s, uint64_t(1) << 30));
    s = base;
    s.compositing.mode = Mode::Dvr;
    EXPECT_FALSE(WeightCache::recordable(s));
}

}  // namespace
}  // namespace ibatm
