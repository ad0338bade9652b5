// BoundMeasures (experiments/bound_measures.h): a measure is bound once per volume and
// parameter set and shared, and a render with shared bound copies is the render.
#include "common/test_volumes.h"
#include "core/renderer.h"
#include "experiments/bound_measures.h"

#include <gtest/gtest.h>

#include <string>

namespace ibatm {
namespace {

RenderSettings withLocalVariance(double weight)
{
    return test::axisSettings(Mode::Ibatm, {{"max_intensity", 1.0}, {"local_variance", weight}});
}

const Measure* measureNamed(const RenderSettings& s, const std::string& name)
{
    for (const auto& m : s.compositing.measures)
        if (m.measure->info().name == name) return m.measure.get();
    return nullptr;
}

TEST(BoundMeasures, EachMeasureIsBoundOncePerParameterSet)
{
    const Volume vol = test::makeRandomVolume(3, {12, 10, 9});
    BoundMeasures cache;
    auto sameParams = [](const std::string&) { return std::string("{radius: 2}"); };
    RenderSettings a = withLocalVariance(0.5), b = withLocalVariance(2.0);
    const Measure* unbound = measureNamed(a, "local_variance");
    const Measure* maxIntensity = measureNamed(a, "max_intensity");
    cache.bind(vol, a, sameParams);
    cache.bind(vol, b, sameParams);
    // One bound copy, shared; max_intensity has nothing to bind and stays itself.
    EXPECT_EQ(cache.size(), 1u);
    EXPECT_NE(measureNamed(a, "local_variance"), unbound);
    EXPECT_EQ(measureNamed(a, "local_variance"), measureNamed(b, "local_variance"));
    EXPECT_EQ(measureNamed(a, "max_intensity"), maxIntensity);
    for (const auto& m : a.compositing.measures) EXPECT_TRUE(m.bound);

    RenderSettings c = withLocalVariance(1.0);
    cache.bind(vol, c, [](const std::string&) { return std::string("{radius: 3}"); });
    EXPECT_EQ(cache.size(), 2u);
    EXPECT_NE(measureNamed(c, "local_variance"), measureNamed(a, "local_variance"));
}

TEST(BoundMeasures, ARenderWithSharedCopiesIsTheRender)
{
    Volume vol = test::makeRandomVolume(4, {14, 12, 10});
    BoundMeasures cache;
    for (const double weight : {0.5, 2.0}) {
        const RenderSettings fresh = withLocalVariance(weight);
        RenderSettings shared = fresh;
        cache.bind(vol, shared, [](const std::string&) { return std::string(); });
        const Image want = render(vol, fresh).image, got = render(vol, shared).image;
        ASSERT_EQ(got.pixels.size(), want.pixels.size());
        for (size_t i = 0; i < want.pixels.size(); ++i) ASSERT_EQ(got.pixels[i], want.pixels[i]) << weight << " " << i;
    }
    EXPECT_EQ(cache.size(), 1u);
}

}  // namespace
}  // namespace ibatm
