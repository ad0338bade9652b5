// renderBatch's shared walk (core/batch_kernel.h) gives every render its separate
// render()'s image: bit for bit with skipping off, within 1e-6 with skipping on (the
// skipping tests' tolerance), over random volumes, orbit cameras, shading, steps and
// batches of 1 to 40 weight vectors (zeros and huge weights included, every built-in
// measure, dvr and mida members among them), members with transfer functions of their own.
#include "common/test_volumes.h"
#include "core/batch_render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>

namespace ibatm {
namespace {

constexpr double kSkipTolerance = 1e-6;

/// Noise everywhere; or noise in a ball, a bright shell and a constant slab in empty
/// space (empty cells to skip, constant cells, cells to sample), the ball small in a
/// large box for every third seed (so rays walk the widest cells and cross empty ends).
Volume randomVolume(uint32_t seed)
{
    std::mt19937 rng(seed);
    const bool padded = seed % 3 == 2;
    std::uniform_int_distribution<int64_t> size(padded ? 80 : 20, padded ? 100 : 36);
    const std::array<int64_t, 3> dims{size(rng), size(rng), size(rng)};
    if (seed % 3 == 0) return test::makeRandomVolume(seed, dims);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<float> noise(size_t(dims[0] * dims[1] * dims[2]));
    for (auto& v : noise) v = u(rng);
    const double cx = 0.5 * double(dims[0] - 1), cy = 0.45 * double(dims[1] - 1), cz = 0.55 * double(dims[2] - 1);
    const double r = (padded ? 0.1 : 0.3) * double(std::min({dims[0], dims[1], dims[2]}));
    return test::makeVolume(
        dims,
        [&](int64_t i, int64_t j, int64_t k) {
            const double d = std::sqrt((i - cx) * (i - cx) + (j - cy) * (j - cy) + (k - cz) * (k - cz));
            if (d < r) return noise[size_t(i + dims[0] * (j + dims[1] * k))];
            if (d < r + 1.5) return 1.0f;
            if (!padded && k >= dims[2] - 6 && i < dims[0] / 3) return 0.35f;
            return 0.0f;
        },
        {1, 1, 1}, std::array<double, 2>{0.0, 1.0});
}

double uni(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

/// What the members of a batch share: camera, sampling, classification, shading.
RenderSettings randomBase(std::mt19937& rng)
{
    RenderSettings s;
    test::randomOrbitView(rng, s);
    s.sampling.jitter = uni(rng, 0, 1) < 0.2;
    s.transfer.opacityScale = uni(rng, 0, 1) < 0.2 ? 1e3 : uni(rng, 0.05, 1.5);
    if (uni(rng, 0, 1) < 0.35) {  // colour: the three-channel loops
        s.transfer.points = {{0.0, 0, 0, 0, 0}, {0.3, 1, 0.2, 0, 0.1}, {0.6, 0.1, 1, 0.3, 0.6}, {1.0, 0.2, 0.3, 1, 1}};
    }
    if (uni(rng, 0, 1) < 0.2) s.transfer.intensityLo = 0.2, s.transfer.intensityHi = 0.9;
    if (uni(rng, 0, 1) < 0.2) s.transfer.gradientLo = 0.05;
    s.shading.enabled = uni(rng, 0, 1) < 0.3;
    s.skipping = uni(rng, 0, 1) < 0.5;
    s.threads = 2;
    return s;
}

/// A transfer function of its own: opacity scale, thresholds, colour points.
void randomTransfer(TransferFunction& tf, std::mt19937& rng)
{
    const double pick = uni(rng, 0, 1);
    if (pick < 0.4) {
        tf.opacityScale = uni(rng, 0.02, 3);
    } else if (pick < 0.6) {
        tf.intensityLo = uni(rng, 0, 0.5), tf.intensityHi = uni(rng, 0.5, 1);
    } else if (pick < 0.75) {
        tf.gradientLo = uni(rng, 0, 0.2);
    } else if (pick < 0.9) {
        tf.points = {{0.0, 0, 0, 0, 0}, {uni(rng, 0.2, 0.8), 0.9, 0.4, 0.1, uni(rng, 0, 1)}, {1.0, 0.1, 0.5, 2, 1}};
    } else {
        tf.points.clear();  // the grey ramp
    }
}

/// Every built-in measure with probability 0.35, weights from 0 to past the float range.
void randomWeights(RenderSettings& s, std::mt19937& rng)
{
    ParamDict none(YAML::Node(YAML::NodeType::Map), nullptr);
    const MeasureRegistry& reg = builtinMeasureRegistry();
    for (const auto& name : reg.names()) {
        if (uni(rng, 0, 1) > 0.35) continue;
        const double pick = uni(rng, 0, 1);
        const double w = pick < 0.1    ? 0.0
                         : pick < 0.2  ? 1e30
                         : pick < 0.25 ? 1e300  // past FLT_MAX: the kernel rounds it to FLT_MAX
                         : pick < 0.3  ? 1e-30
                         : name == "depth" ? uni(rng, 0, 100)
                                           : uni(rng, 0, 3);
        s.compositing.measures.push_back({reg.create(name, none), w});
    }
}

/// K members over one base: ibatm with random weights, some dvr; mida with random γ
/// (with skipping on, a batch is either all mida or none, as sharesWalk asks).
std::vector<RenderSettings> randomBatch(std::mt19937& rng, const RenderSettings& base, int k)
{
    const double midaShare = base.skipping ? (uni(rng, 0, 1) < 0.3 ? 1.0 : 0.0) : 0.25;
    std::vector<RenderSettings> batch;
    for (int j = 0; j < k; ++j) {
        RenderSettings s = base;
        const double pick = uni(rng, 0, 1);
        if (pick < midaShare) {
            s.compositing.mode = Mode::Mida;
            s.compositing.gamma = uni(rng, 0, 1) < 0.2 ? -1.0 : uni(rng, -1, 1);
            if (s.compositing.gamma <= 0 && uni(rng, 0, 1) < 0.5) s.compositing.midaBlend = MidaBlend::InLoop;
        } else if (pick < midaShare + 0.1) {
            s.compositing.mode = Mode::Dvr;
        } else {
            s.compositing.mode = Mode::Ibatm;
            randomWeights(s, rng);
        }
        if (uni(rng, 0, 1) < 0.2) s.tonemap.brightness = 2, s.tileSize = 7, s.threads = 1;  // change no bit
        if (uni(rng, 0, 1) < 0.3) randomTransfer(s.transfer, rng);  // its own classification
        batch.push_back(std::move(s));
    }
    return batch;
}

/// Largest |a − b| over the pixels; +Inf when a pair differs in NaN-ness or shape.
double maxDifference(const Image& a, const Image& b)
{
    if (a.pixels.size() != b.pixels.size()) return std::numeric_limits<double>::infinity();
    double worst = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        if (std::isnan(a.pixels[i]) || std::isnan(b.pixels[i])) return std::numeric_limits<double>::infinity();
        worst = std::max(worst, double(std::abs(a.pixels[i] - b.pixels[i])));
    }
    return worst;
}

TEST(BatchRender, EveryBatchedImageEqualsItsSeparateRender)
{
    std::mt19937 rng(2010);
    int cases = 0, skippingCases = 0, batched = 0;
    for (uint32_t seed = 1; seed <= 30; ++seed) {
        Volume vol = randomVolume(seed);
        const RenderSettings base = randomBase(rng);
        const int k = seed <= 2 ? int(seed) : int(uni(rng, 1, 41));
        const std::vector<RenderSettings> batch = randomBatch(rng, base, k);
        std::vector<BatchWalk> walks;
        const std::vector<RenderResult> together = renderBatch(vol, batch, &walks);
        ASSERT_EQ(together.size(), batch.size());
        // One walk for the members that need gradients, one for those that do not.
        std::set<bool> needs;
        for (const auto& m : batch) needs.insert((requiredInputs(m) & kNeedGradient) != 0);
        EXPECT_EQ(walks.size(), needs.size()) << "seed " << seed;
        for (size_t j = 0; j < batch.size(); ++j) {
            const RenderResult alone = render(vol, batch[j]);
            const RenderResult& r = together[j];
            const double error = maxDifference(r.image, alone.image);
            const auto& comp = batch[j].compositing;
            const std::string what = std::string(modeName(comp.mode)) + " seed " + std::to_string(seed) + " member " +
                                     std::to_string(j) + " of " + std::to_string(k) + " measures " +
                                     std::to_string(comp.measures.size()) + (base.skipping ? " skipping" : "");
            if (base.skipping) {
                EXPECT_LE(error, kSkipTolerance) << what;
            } else {
                EXPECT_EQ(error, 0.0) << what;
            }
            EXPECT_EQ(r.stats.rays, alone.stats.rays) << what;
            EXPECT_EQ(r.stats.samplesNominal, alone.stats.samplesNominal) << what;
            EXPECT_LE(r.stats.samplesEvaluated, r.stats.samplesNominal) << what;
            if (!base.skipping) {
                EXPECT_EQ(r.stats.samplesEvaluated, r.stats.samplesNominal) << what;
            }
            EXPECT_GE(r.stats.renderMs, 0.0);
        }
        ++cases;
        skippingCases += base.skipping;
        batched += k > 1;
    }
    EXPECT_GT(skippingCases, 5);
    EXPECT_LT(skippingCases, cases - 5);
    EXPECT_GT(batched, 20);
}

/// The walk skips: with empty space around the object, a batch with skipping takes
/// fewer samples than without, and its images still match.
TEST(BatchRender, SkippingWalkTakesFewerSamples)
{
    std::mt19937 rng(7);
    Volume vol = randomVolume(4);
    RenderSettings base = randomBase(rng);
    base.camera.width = base.camera.height = 32;
    base.transfer = TransferFunction{};
    base.transfer.opacityScale = 0.5;
    base.shading.enabled = false;
    std::vector<RenderSettings> batch;
    ParamDict none(YAML::Node(YAML::NodeType::Map), nullptr);
    for (int j = 0; j < 9; ++j) {
        RenderSettings s = base;
        s.compositing.mode = Mode::Ibatm;
        if (j % 3) s.compositing.measures.push_back({builtinMeasureRegistry().create("max_intensity", none), 0.3 * j});
        if (j / 3) s.compositing.measures.push_back({builtinMeasureRegistry().create("max_gradient", none), 0.4 * j});
        batch.push_back(s);
    }
    for (auto& s : batch) s.skipping = false;
    const auto off = renderBatch(vol, batch);
    for (auto& s : batch) s.skipping = true;
    const auto on = renderBatch(vol, batch);
    for (size_t j = 0; j < batch.size(); ++j) {
        EXPECT_LE(maxDifference(on[j].image, off[j].image), kSkipTolerance) << j;
        EXPECT_LT(on[j].stats.samplesEvaluated, off[j].stats.samplesEvaluated) << j;
    }
}

/// A span that a measure may cross only while α_dst = 0 (depth, after the object, where
/// every δ of depth is Δ/L) is crossed only while every member's α_dst is 0: a member
/// with depth sees the samples that lower its α there, however transparent they are.
TEST(BatchRender, SpansNeedingZeroAlphaWaitForEveryMember)
{
    // A small noisy ball in a large empty box, sampled finely: long empty ends.
    std::mt19937 noise(5);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Volume vol = test::makeVolume(
        {100, 96, 104},
        [&](int64_t i, int64_t j, int64_t k) {
            const double d = std::sqrt((i - 50.0) * (i - 50.0) + (j - 47.0) * (j - 47.0) + (k - 52.0) * (k - 52.0));
            return d < 10 ? 0.3f + 0.7f * u(noise) : 0.0f;
        },
        {1, 1, 1}, std::array<double, 2>{0.0, 1.0});
    ParamDict none(YAML::Node(YAML::NodeType::Map), nullptr);
    const MeasureRegistry& reg = builtinMeasureRegistry();
    std::mt19937 rng(3);
    for (int view = 0; view < 6; ++view) {
        RenderSettings base = randomBase(rng);
        base.transfer = TransferFunction{};
        base.transfer.opacityScale = 2.0;
        base.shading.enabled = false;
        base.skipping = true;
        base.sampling.step = 0.5;
        base.camera.perspective = false;
        std::vector<RenderSettings> batch(3, base);
        for (auto& s : batch) s.compositing.mode = Mode::Ibatm;
        batch[0].compositing.measures.push_back({reg.create("max_intensity", none), 0.2});
        batch[1].compositing.measures.push_back({reg.create("depth", none), 8.0});
        batch[2].compositing.measures.push_back({reg.create("intensity_increase", none), 0.5});
        const auto together = renderBatch(vol, batch);
        for (size_t j = 0; j < batch.size(); ++j) {
            const RenderResult alone = render(vol, batch[j]);
            EXPECT_LE(maxDifference(together[j].image, alone.image), kSkipTolerance)
                << "view " << view << " member " << j;
        }
    }
}

}  // namespace
}  // namespace ibatm
