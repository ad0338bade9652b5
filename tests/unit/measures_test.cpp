// Exact δ sequences of the built-in measures on hand-made rays (SPEC §4), and generic
// properties checked for every registered measure: the built-ins, the example plugin of
// experiments/plugin_template and every plugin of IBATM_PLUGIN_PATH, so a new measure
// (in the tree or a plugin) is tested for free. Each is built from its MeasureInfo
// example parameters and bound to a small random volume, and reads random positions.
#include "common/test_volumes.h"
#include "core/measure_plugin.h"
#include "core/param_dict.h"
#include "measures/register_builtin.h"

#include <gtest/gtest.h>

#include <bit>
#include <random>
#include <vector>

namespace ibatm {
namespace {

constexpr double kExact = 1e-7;  // float arithmetic on values of order 1

/// Built-ins, the example plugin, and IBATM_PLUGIN_PATH (a researcher's own plugin).
const MeasureRegistry& testRegistry()
{
    static const MeasureRegistry kRegistry =
        measureRegistryWithPlugins({std::string(IBATM_TEST_PLUGIN_DIR) + "/libiso_crossing.so"});
    return kRegistry;
}

/// The volume every measure is bound to in these tests (the positions lie in its box).
const Volume& bindVolume()
{
    static const Volume kVolume = test::makeRandomVolume(7, {16, 14, 12});
    return kVolume;
}

/// The measure built from its example parameters and bound to bindVolume().
std::shared_ptr<const Measure> makeMeasure(const std::string& name)
{
    const std::string& example = testRegistry().info(name).example;
    auto origin = std::make_shared<ConfigOrigin>();
    origin->file = "measures_test.yaml";
    ParamDict params(example.empty() ? YAML::Node(YAML::NodeType::Map) : YAML::Load(example), origin,
                     "compositing.measures." + name);
    auto m = testRegistry().create(name, params);
    params.checkUnused();
    if (auto bound = m->bind(bindVolume())) m = bound;
    return m;
}

/// Sample positions: a random walk through the bind volume's box, as along a ray.
std::vector<std::array<double, 3>> randomPositions(size_t n, uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto& dims = bindVolume().geometry().dims;
    std::array<double, 3> p{}, dir{};
    for (int a = 0; a < 3; ++a) p[a] = u(rng) * double(dims[a] - 1), dir[a] = u(rng) - 0.5;
    std::vector<std::array<double, 3>> out(n);
    for (auto& q : out) {
        for (int a = 0; a < 3; ++a) {
            p[a] += 0.4 * dir[a];
            if (p[a] < 0 || p[a] > double(dims[a] - 1)) dir[a] = -dir[a], p[a] = std::clamp(p[a], 0.0, double(dims[a] - 1));
        }
        q = p;
    }
    return out;
}

/// Fills sample i of a segment.
template <class Real>
void setSample(SegmentT<Real>& seg, int i, double s, double g, double d, const std::array<double, 3>& p)
{
    seg.s[i] = Real(s), seg.g[i] = Real(g), seg.d[i] = Real(d);
    seg.x[i] = Real(p[0]), seg.y[i] = Real(p[1]), seg.z[i] = Real(p[2]);
}

/// The δ of one measure along a ray whose samples have value s and gradient g,
/// fed in segments of `segment` samples (state carried across segments).
template <class Real>
std::vector<Real> deltas(const std::string& name, const std::vector<double>& s, const std::vector<double>& g,
                         Real stepOverL = 0, int segment = SegmentT<Real>::kCapacity)
{
    const auto m = makeMeasure(name);
    const auto pos = randomPositions(s.size(), uint32_t(s.size()));
    MeasureStateT<Real> st{};
    std::vector<Real> out;
    for (size_t first = 0; first < s.size(); first += size_t(segment)) {
        SegmentT<Real> seg;
        seg.first = int64_t(first);
        seg.count = int(std::min(s.size() - first, size_t(segment)));
        seg.stepOverL = stepOverL;
        Real sum[SegmentT<Real>::kCapacity] = {};
        for (int i = 0; i < seg.count; ++i) {
            const size_t k = first + size_t(i);
            setSample(seg, i, s[k], g.empty() ? 0.0 : g[k], double(k) * double(stepOverL), pos[k]);
        }
        m->accumulate(seg, Real(1), st, sum);
        out.insert(out.end(), sum, sum + seg.count);
    }
    return out;
}

void expectDeltas(const std::vector<float>& got, const std::vector<double>& want)
{
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], kExact) << "sample " << i;
}

const std::vector<double> kRamp = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5};
const std::vector<double> kStep = {0.2, 0.2, 0.8, 0.8, 0.3, 0.3};
const std::vector<double> kSpike = {0.1, 0.1, 0.9, 0.1, 0.1, 0.6};
const std::vector<double> kConstant = {0.5, 0.5, 0.5, 0.5, 0.5, 0.5};

TEST(MaxIntensity, HandMadeRays)
{
    expectDeltas(deltas<float>("max_intensity", kRamp, {}), {0, .1, .1, .1, .1, .1});
    expectDeltas(deltas<float>("max_intensity", kStep, {}), {0, 0, .6, 0, 0, 0});
    expectDeltas(deltas<float>("max_intensity", kSpike, {}), {0, 0, .8, 0, 0, 0});
    expectDeltas(deltas<float>("max_intensity", kConstant, {}), {0, 0, 0, 0, 0, 0});
}

TEST(MaxGradient, HandMadeRaysReadTheGradient)
{
    const std::vector<double> zero(6, 0.0);
    expectDeltas(deltas<float>("max_gradient", zero, kRamp), {0, .1, .1, .1, .1, .1});
    expectDeltas(deltas<float>("max_gradient", zero, kSpike), {0, 0, .8, 0, 0, 0});
    expectDeltas(deltas<float>("max_gradient", kRamp, kConstant), {0, 0, 0, 0, 0, 0});
}

TEST(GradientIncrease, HandMadeRays)
{
    const std::vector<double> zero(6, 0.0);
    expectDeltas(deltas<float>("gradient_increase", zero, kSpike), {0, 0, .8, 0, 0, .5});
    expectDeltas(deltas<float>("gradient_increase", zero, kStep), {0, 0, .6, 0, 0, 0});
    expectDeltas(deltas<float>("gradient_increase", zero, kConstant), {0, 0, 0, 0, 0, 0});
}

TEST(IntensityIncrease, HandMadeRays)
{
    expectDeltas(deltas<float>("intensity_increase", kRamp, {}), {0, .1, .1, .1, .1, .1});
    // Unlike max_intensity, a second rise after a fall counts again.
    expectDeltas(deltas<float>("intensity_increase", kSpike, {}), {0, 0, .8, 0, 0, .5});
    expectDeltas(deltas<float>("intensity_increase", kConstant, {}), {0, 0, 0, 0, 0, 0});
}

TEST(IntensityDifference, HandMadeRays)
{
    expectDeltas(deltas<float>("intensity_difference", kSpike, {}), {0, 0, .8, .8, 0, .5});
    expectDeltas(deltas<float>("intensity_difference", kStep, {}), {0, 0, .6, 0, .5, 0});
    expectDeltas(deltas<float>("intensity_difference", kConstant, {}), {0, 0, 0, 0, 0, 0});
}

TEST(Depth, IsTheStepOverTheDiagonal)
{
    const float stepOverL = 1.0f / 443.0f;
    const auto d = deltas<float>("depth", kSpike, {}, stepOverL);
    expectDeltas(d, {0, stepOverL, stepOverL, stepOverL, stepOverL, stepOverL});
}

// --- generic properties, over every registered measure ----------------------------------

class EveryMeasure : public ::testing::TestWithParam<std::string> {};

std::vector<double> randomSeries(std::mt19937& rng, size_t n)
{
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> v(n);
    for (auto& x : v) x = u(rng);
    return v;
}

TEST_P(EveryMeasure, FirstSampleHasNoDelta)
{
    std::mt19937 rng(1);
    for (int trial = 0; trial < 20; ++trial) {
        const auto d = deltas<double>(GetParam(), randomSeries(rng, 5), randomSeries(rng, 5), 0.01);
        EXPECT_EQ(d[0], 0.0);
    }
}

TEST_P(EveryMeasure, SegmentBoundariesDoNotMatter)
{
    std::mt19937 rng(2);
    const auto s = randomSeries(rng, 300), g = randomSeries(rng, 300);
    const auto whole = deltas<double>(GetParam(), s, g, 0.003);
    for (const int seg : {1, 3, 17, 64}) {
        const auto split = deltas<double>(GetParam(), s, g, 0.003, seg);
        ASSERT_EQ(split.size(), whole.size());
        for (size_t i = 0; i < whole.size(); ++i) EXPECT_EQ(split[i], whole[i]) << "segment " << seg;
    }
}

TEST_P(EveryMeasure, FloatMatchesDoubleAndStaysFinite)
{
    constexpr double kFloatVsDouble = 2e-6;
    std::mt19937 rng(3);
    const auto s = randomSeries(rng, 500), g = randomSeries(rng, 500);
    const auto f = deltas<float>(GetParam(), s, g, 0.002f);
    const auto d = deltas<double>(GetParam(), s, g, 0.002);
    for (size_t i = 0; i < d.size(); ++i) {
        ASSERT_TRUE(std::isfinite(f[i]));
        EXPECT_NEAR(f[i], d[i], kFloatVsDouble) << "sample " << i;
    }
}

TEST_P(EveryMeasure, DescribesItself)
{
    const MeasureInfo& info = testRegistry().info(GetParam());
    EXPECT_EQ(info.name, GetParam());
    EXPECT_FALSE(info.description.empty());
    EXPECT_FALSE(makeMeasure(GetParam())->toString().empty());
}

/// A span the measure agrees to skip must leave the state it would have reached by
/// sampling, and (unless α_dst is 0 before it) every δ in it must be 0.
TEST_P(EveryMeasure, SkipIsExactWhereItIsTaken)
{
    const auto m = makeMeasure(GetParam());
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int taken = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const int prefix = trial % 4 == 0 ? 0 : 1 + int(rng() % 30);
        const int spanCount = 1 + int(rng() % 40);
        const double lo = u(rng), width = trial % 3 == 0 ? 0.0 : 0.2 * u(rng);
        const double gMax = u(rng);
        SkipSpan span;
        span.first = prefix, span.count = spanCount;
        span.sMin = float(lo), span.sMax = float(lo + width), span.gMax = float(gMax);
        span.alphaZero = trial % 2 == 1;
        const auto pos = randomPositions(size_t(prefix + spanCount), uint32_t(trial));

        Segment seg;
        seg.stepOverL = 0.01f;
        MeasureState sampled{};
        float sum[Segment::kCapacity] = {};
        seg.first = 0, seg.count = prefix;
        for (int i = 0; i < prefix; ++i) setSample(seg, i, u(rng), u(rng), 0.01 * i, pos[size_t(i)]);
        if (prefix > 0) m->accumulate(seg, 1.0f, sampled, sum);
        MeasureState skipped = sampled;
        if (!m->skip(span, skipped)) continue;
        ++taken;
        std::fill(sum, sum + Segment::kCapacity, 0.0f);
        seg.first = prefix, seg.count = spanCount;
        for (int i = 0; i < spanCount; ++i) {
            // Span samples within the declared bounds; the ends of [sMin, sMax] included.
            const double s = i == 0 ? span.sMin : (i == 1 ? span.sMax : lo + width * u(rng));
            setSample(seg, i, std::min<double>(s, span.sMax), gMax * u(rng), 0.01 * (prefix + i),
                      pos[size_t(prefix + i)]);
        }
        m->accumulate(seg, 1.0f, sampled, sum);
        for (int k = 0; k < 4; ++k) EXPECT_EQ(skipped.v[k], sampled.v[k]) << "trial " << trial << " state " << k;
        if (!span.alphaZero) {
            for (int i = 0; i < spanCount; ++i) {
                EXPECT_EQ(sum[i], 0.0f) << "trial " << trial << " sample " << i;
            }
        }
    }
    RecordProperty("skips_taken", taken);
}

/// A measure's lane path (a packet of segments in lock-step) gives each lane the bits of
/// its own segment-wise float path, whatever the lanes' starts and lengths.
TEST_P(EveryMeasure, LanePathMatchesSegmentPathBitForBit)
{
    const auto m = makeMeasure(GetParam());
    if (!m->hasLanePath()) GTEST_SKIP() << "no lane path";
    constexpr int kLanes = LaneSegments::kLanes, kRows = Segment::kCapacity;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int trial = 0; trial < 50; ++trial) {
        alignas(64) float s[kRows * kLanes], g[kRows * kLanes], sum[kRows * kLanes] = {};
        alignas(64) float x[kRows * kLanes], y[kRows * kLanes], z[kRows * kLanes];
        const auto& dims = bindVolume().geometry().dims;
        // Positions over the bind volume's box and a voxel beyond it (clamped reads).
        auto coordinate = [&](int a) { return -1.0f + u(rng) * float(dims[a] + 1); };
        for (int b = 0; b < kRows * kLanes; ++b) {
            s[b] = u(rng), g[b] = u(rng);
            x[b] = coordinate(0), y[b] = coordinate(1), z[b] = coordinate(2);
        }
        int64_t first[kLanes] = {};
        int count[kLanes] = {};
        float stepOverL[kLanes] = {};
        MeasureState lane[kLanes], own[kLanes];
        MeasureState* st[kLanes];
        const int lanes = 1 + int(rng() % kLanes);
        for (int l = 0; l < lanes; ++l) {
            first[l] = rng() % 3 == 0 ? 0 : int64_t(rng() % 500);
            count[l] = 1 + int(rng() % kRows);
            stepOverL[l] = 0.01f * u(rng);
            for (int k = 0; k < 4; ++k) lane[l].v[k] = own[l].v[k] = u(rng);
            st[l] = &lane[l];
        }
        LaneSegments seg;
        seg.lanes = lanes, seg.span = kRows, seg.s = s, seg.g = g, seg.first = first, seg.count = count;
        seg.stepOverL = stepOverL;
        seg.x = x, seg.y = y, seg.z = z;
        const float w = 0.25f + u(rng);
        m->accumulateLanes(seg, w, st, sum);
        for (int l = 0; l < lanes; ++l) {
            Segment one;
            one.first = first[l], one.count = count[l], one.stepOverL = stepOverL[l];
            float ownSum[kRows] = {};
            for (int i = 0; i < count[l]; ++i) {
                const int b = i * kLanes + l;
                one.s[i] = s[b], one.g[i] = g[b], one.x[i] = x[b], one.y[i] = y[b], one.z[i] = z[b];
            }
            m->accumulate(one, w, own[l], ownSum);
            for (int i = 0; i < count[l]; ++i)
                ASSERT_EQ(std::bit_cast<uint32_t>(sum[i * kLanes + l]), std::bit_cast<uint32_t>(ownSum[i]))
                    << "trial " << trial << " lane " << l << " sample " << i;
            for (int k = 0; k < 4; ++k)
                ASSERT_EQ(std::bit_cast<uint32_t>(lane[l].v[k]), std::bit_cast<uint32_t>(own[l].v[k]));
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryMeasure, ::testing::ValuesIn(testRegistry().names()),
                         [](const auto& test) { return test.param; });

}  // namespace
}  // namespace ibatm
