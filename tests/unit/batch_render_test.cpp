// sharesWalk's rules: renders share a walk when they differ only in what classifies or
// composites the samples (weights, measures, γ, transfer function, mode among dvr, ibatm
// and mida) or in keys that change no bit (tonemap, tiles, threads), and never when
// anything that changes the samples differs.
#include "common/test_volumes.h"
#include "core/batch_render.h"

#include <gtest/gtest.h>

#include <functional>

namespace ibatm {
namespace {

RenderSettings ibatmSettings()
{
    RenderSettings s;
    s.camera.type = CameraSettings::Type::Orbit;
    s.compositing.mode = Mode::Ibatm;
    ParamDict none(YAML::Node(YAML::NodeType::Map), nullptr);
    s.compositing.measures.push_back({builtinMeasureRegistry().create("max_intensity", none), 1.0});
    return s;
}

bool sharesAfter(const std::function<void(RenderSettings&)>& change, RenderSettings a = ibatmSettings())
{
    RenderSettings b = a;
    change(b);
    EXPECT_EQ(sharesWalk(a, b), sharesWalk(b, a));  // symmetric
    return sharesWalk(a, b);
}

TEST(SharesWalk, CompositingClassificationAndBitNeutralKeysShare)
{
    ParamDict none(YAML::Node(YAML::NodeType::Map), nullptr);
    EXPECT_TRUE(sharesAfter([](RenderSettings&) {}));
    EXPECT_TRUE(sharesAfter([](RenderSettings& s) { s.compositing.measures[0].weight = 7; }));
    EXPECT_TRUE(sharesAfter([](RenderSettings& s) { s.compositing.measures.clear(); }));
    EXPECT_TRUE(sharesAfter([&](RenderSettings& s) {
        s.compositing.measures.push_back({builtinMeasureRegistry().create("depth", none), 3.0});
    }));
    EXPECT_TRUE(sharesAfter([](RenderSettings& s) { s.compositing.mode = Mode::Dvr; }));
    EXPECT_TRUE(sharesAfter([](RenderSettings& s) { s.tonemap.brightness = 3, s.tonemap.gamma = 2.2; }));
    EXPECT_TRUE(sharesAfter([](RenderSettings& s) { s.tileSize = 5, s.threads = 1; }));
    EXPECT_TRUE(sharesAfter([](RenderSettings& s) { s.compositing.attenuation = 0.5; }));
    // Classification: each render is classified with its own transfer function.
    EXPECT_TRUE(sharesAfter([](RenderSettings& s) { s.transfer.opacityScale = 0.5; }));
    EXPECT_TRUE(sharesAfter([](RenderSettings& s) { s.transfer.intensityLo = 0.1; }));
    // A gradient threshold or measure makes the render sample s from the packed layout,
    // which agrees with the native voxels' s to ulps only: no shared walk with one that does not.
    EXPECT_FALSE(sharesAfter([](RenderSettings& s) { s.transfer.gradientHi = 0.9; }));
    EXPECT_FALSE(sharesAfter([&](RenderSettings& s) {
        s.compositing.measures.push_back({builtinMeasureRegistry().create("max_gradient", none), 1.0});
    }));
    EXPECT_TRUE(sharesAfter([](RenderSettings& s) { s.transfer.points = {{0, 0, 0, 0, 0}, {1, 1, 0, 0, 1}}; }));
    // Shading parameters do not matter while shading is off.
    EXPECT_TRUE(sharesAfter([](RenderSettings& s) { s.shading.ambient = 0.9; }));
    RenderSettings mida = ibatmSettings();
    mida.compositing.mode = Mode::Mida;
    EXPECT_TRUE(sharesAfter([](RenderSettings& s) { s.compositing.gamma = 0.7; }, mida));
    EXPECT_TRUE(sharesAfter([](RenderSettings& s) { s.compositing.gamma = -0.3; }, mida));
    // Voreen's in-loop blend is the post blend for γ ≤ 0.
    EXPECT_TRUE(sharesAfter([](RenderSettings& s) { s.compositing.midaBlend = MidaBlend::InLoop; }, mida));
}

TEST(SharesWalk, AnythingThatChangesTheSamplesDoesNot)
{
    const std::vector<std::function<void(RenderSettings&)>> changes = {
        [](RenderSettings& s) { s.sampling.step = 0.5; },
        [](RenderSettings& s) { s.sampling.offset = 0.25; },
        [](RenderSettings& s) { s.sampling.jitter = true; },
        [](RenderSettings& s) { s.sampling.seed = 3; },
        [](RenderSettings& s) { s.camera.azimuth += 1; },
        [](RenderSettings& s) { s.camera.elevation += 1; },
        [](RenderSettings& s) { s.camera.zoom = 2; },
        [](RenderSettings& s) { s.camera.roll = 180; },
        [](RenderSettings& s) { s.camera.perspective = true; },
        [](RenderSettings& s) { s.camera.fov = 40; },
        [](RenderSettings& s) { s.camera.width = 100; },
        [](RenderSettings& s) { s.camera.height = 100; },
        [](RenderSettings& s) { s.camera.type = CameraSettings::Type::Axis; },
        [](RenderSettings& s) { s.camera.axis = 0; },
        [](RenderSettings& s) { s.camera.axisSign = -1; },
        [](RenderSettings& s) { s.precision = Precision::Double; },
        [](RenderSettings& s) { s.skipping = false; },
        [](RenderSettings& s) { s.shading.enabled = true; },
        [](RenderSettings& s) { s.compositing.mode = Mode::Mip; },
        [](RenderSettings& s) { s.compositing.mode = Mode::Mgmp; },
        [](RenderSettings& s) { s.compositing.mode = Mode::Minip; },
        [](RenderSettings& s) { s.compositing.mode = Mode::Average; },
        [](RenderSettings& s) { s.compositing.mode = Mode::AttenuatedMip; },
        // mida never skips: with skipping on it would cost dvr and ibatm theirs.
        [](RenderSettings& s) { s.compositing.mode = Mode::Mida; },
    };
    for (size_t i = 0; i < changes.size(); ++i) EXPECT_FALSE(sharesAfter(changes[i])) << "change " << i;
    RenderSettings shaded = ibatmSettings();
    shaded.shading.enabled = true;
    EXPECT_FALSE(sharesAfter([](RenderSettings& s) { s.shading.specular = 0.9; }, shaded));
    // Double precision never shares, not even with itself.
    RenderSettings reference = ibatmSettings();
    reference.precision = Precision::Double;
    EXPECT_FALSE(sharesWalk(reference, reference));
    // Voreen's in-loop blend with γ > 0 is not batched.
    RenderSettings voreen = ibatmSettings();
    voreen.compositing.mode = Mode::Mida;
    voreen.compositing.gamma = 0.5;
    voreen.compositing.midaBlend = MidaBlend::InLoop;
    EXPECT_FALSE(sharesWalk(voreen, voreen));
    // Without skipping, mida shares with dvr and ibatm: nothing is lost.
    RenderSettings plain = ibatmSettings();
    plain.skipping = false;
    EXPECT_TRUE(sharesAfter([](RenderSettings& s) { s.compositing.mode = Mode::Mida; }, plain));
}

}  // namespace
}  // namespace ibatm
