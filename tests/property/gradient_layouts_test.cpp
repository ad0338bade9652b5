// The two gradient layouts of a dense volume (GradientLayout in core/volume.h): the
// packed {s, ∇s/G} records and the voxels' stencil at sample time, on random volumes of
// every native voxel type and random orbit cameras, in the modes that read gradients.
// Each meets the float64 reference path, and they meet each other closer still: they
// differ only in where ∇s/G is rounded (in double per voxel, or in float per sample).
#include "common/test_volumes.h"
#include "core/renderer.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

namespace ibatm {
namespace {

constexpr double kReferenceTolerance = 1e-4;
constexpr double kLayoutTolerance = 1e-5;

/// Random voxels of `type` over much of its range, smoothed along x so that gradients
/// vary less wildly than noise.
std::shared_ptr<RawGrid> randomGrid(VoxelType type, const std::array<int64_t, 3>& dims, std::mt19937& rng)
{
    auto g = std::make_shared<RawGrid>();
    g->dims = dims;
    g->type = type;
    const size_t n = g->voxelCount();
    g->data.resize(n * voxelTypeSize(type));
    std::uniform_real_distribution<double> u(0, 1);
    double prev = u(rng);
    for (size_t i = 0; i < n; ++i) {
        const double x = prev = 0.5 * prev + 0.5 * u(rng);
        std::byte* p = g->data.data() + i * voxelTypeSize(type);
        switch (type) {
        case VoxelType::UInt8: { const uint8_t v = uint8_t(x * 255.99); std::memcpy(p, &v, 1); break; }
        case VoxelType::UInt16: { const uint16_t v = uint16_t(x * 65535.99); std::memcpy(p, &v, 2); break; }
        case VoxelType::Int16: { const int16_t v = int16_t(x * 60000 - 30000); std::memcpy(p, &v, 2); break; }
        case VoxelType::Float32: { const float v = float(x * 10 - 3); std::memcpy(p, &v, 4); break; }
        case VoxelType::Float64: { const double v = x * 2 + 5; std::memcpy(p, &v, 8); break; }
        }
    }
    return g;
}

double worstError(const Image& a, const Image& b)
{
    double worst = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        const double r = b.pixels[i];
        worst = std::max(worst, std::abs(double(a.pixels[i]) - r) / std::max(1.0, std::abs(r)));
    }
    return worst;
}

TEST(GradientLayouts, PackedStencilAndReferenceAgreeOnEveryVoxelType)
{
    const VoxelType types[] = {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32,
                               VoxelType::Float64};
    double worstLayouts = 0, worstReference = 0;
    for (uint32_t seed = 1; seed <= 40; ++seed) {
        std::mt19937 rng(seed);
        auto uni = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
        auto pick = [&](int n) { return int(std::uniform_int_distribution<int>(0, n - 1)(rng)); };
        const VoxelType type = types[seed % 5];
        const std::array<int64_t, 3> dims{3 + pick(14), 3 + pick(14), 3 + pick(14)};
        const auto raw = randomGrid(type, dims, rng);
        raw->spacing = {uni(0.5, 2), uni(0.5, 2), uni(0.5, 2)};
        const int kind = pick(3);
        RenderSettings s = kind == 0 ? test::axisSettings(Mode::Mgmp)
                           : kind == 1 ? test::axisSettings(Mode::Ibatm, {{"max_intensity", uni(0, 2)},
                                                                          {"max_gradient", uni(0, 2)},
                                                                          {"gradient_increase", uni(0, 1)}})
                                       : test::axisSettings(Mode::Dvr);
        s.shading.enabled = kind == 2;
        s.camera.type = CameraSettings::Type::Orbit;
        s.camera.azimuth = uni(0, 360);
        s.camera.elevation = uni(-80, 80);
        s.camera.perspective = pick(2) == 1;
        s.camera.width = 12 + pick(20);
        s.camera.height = 12 + pick(20);
        s.sampling.step = uni(0.3, 1.5);
        const std::string text = std::string("seed ") + std::to_string(seed) + " " + voxelTypeName(type) + " " +
                                 modeName(s.compositing.mode) + (s.shading.enabled ? " shaded" : "");
        Image images[3];
        std::string layouts[3];
        const GradientPolicy::Choice choices[3] = {GradientPolicy::Choice::Packed, GradientPolicy::Choice::Stencil,
                                                   GradientPolicy::Choice::Packed};
        for (int v = 0; v < 3; ++v) {
            Volume vol;
            vol.dense = std::make_shared<DenseField>(raw, std::nullopt);
            vol.dense->setGradientPolicy({choices[v], 0});
            RenderSettings sv = s;
            sv.precision = v == 2 ? Precision::Double : Precision::Float;
            RenderResult r = render(vol, sv);
            images[v] = std::move(r.image);
            layouts[v] = r.stats.gradientLayout;
        }
        EXPECT_EQ(layouts[0], "packed") << text;
        EXPECT_EQ(layouts[1], "stencil") << text;
        const double layoutsError = worstError(images[1], images[0]);
        const double referenceError = std::max(worstError(images[0], images[2]), worstError(images[1], images[2]));
        EXPECT_LE(layoutsError, kLayoutTolerance) << text;
        EXPECT_LE(referenceError, kReferenceTolerance) << text;
        worstLayouts = std::max(worstLayouts, layoutsError);
        worstReference = std::max(worstReference, referenceError);
    }
    RecordProperty("max_error_between_layouts", std::to_string(worstLayouts));
    RecordProperty("max_error_to_reference", std::to_string(worstReference));
}

TEST(GradientLayouts, TheBudgetPicksStencilWhenPackedDoesNotFit)
{
    std::mt19937 rng(3);
    const auto raw = randomGrid(VoxelType::UInt16, {30, 20, 10}, rng);
    const uint64_t native = 30 * 20 * 10 * 2, packed = DenseField::packedBytesFor({30, 20, 10});
    for (const auto& [budget, want] : {std::pair{native + packed, GradientLayout::Packed},
                                       std::pair{native + packed - 1, GradientLayout::Stencil},
                                       std::pair{uint64_t(1), GradientLayout::Stencil}}) {
        Volume vol;
        vol.dense = std::make_shared<DenseField>(raw, std::nullopt);
        EXPECT_EQ(vol.dense->volumeBytes(), native);
        vol.dense->setGradientPolicy({GradientPolicy::Choice::Auto, budget});
        RenderSettings s = test::axisSettings(Mode::Mgmp);
        const RenderResult r = render(vol, s);
        EXPECT_EQ(vol.dense->gradientLayout(), want) << budget;
        EXPECT_EQ(r.stats.gradientLayout, gradientLayoutName(want));
        EXPECT_EQ(r.stats.volumeBytes, want == GradientLayout::Packed ? native + packed : native);
    }
    // Forced layouts ignore the budget.
    Volume vol;
    vol.dense = std::make_shared<DenseField>(raw, std::nullopt);
    vol.dense->setGradientPolicy({GradientPolicy::Choice::Packed, 1});
    vol.computeGradients();
    EXPECT_EQ(vol.dense->gradientLayout(), GradientLayout::Packed);
}

TEST(GradientLayouts, StencilComponentsHaveThePackedBits)
{
    // gradientComponent() (the macro grid's and the tests' view) gives the packed bits in
    // either layout.
    std::mt19937 rng(8);
    for (const VoxelType type : {VoxelType::UInt8, VoxelType::Int16, VoxelType::Float32, VoxelType::Float64}) {
        const auto raw = randomGrid(type, {7, 1, 5}, rng);
        raw->spacing = {0.7, 1, 1.9};
        DenseField packed(raw, std::nullopt), stencil(raw, std::nullopt);
        packed.setGradientPolicy({GradientPolicy::Choice::Packed, 0});
        stencil.setGradientPolicy({GradientPolicy::Choice::Stencil, 0});
        packed.computeGradients();
        stencil.computeGradients();
        ASSERT_EQ(stencil.gradientLayout(), GradientLayout::Stencil);
        EXPECT_TRUE(stencil.valueGradients().empty());
        EXPECT_EQ(packed.gradientMax(), stencil.gradientMax());
        for (int64_t k = 0; k < 5; ++k)
            for (int64_t i = 0; i < 7; ++i)
                for (int c = 0; c < 3; ++c)
                    EXPECT_EQ(packed.gradientComponent(i, 0, k, c), stencil.gradientComponent(i, 0, k, c))
                        << voxelTypeName(type) << " " << i << " " << k << " " << c;
    }
}

}  // namespace
}  // namespace ibatm
