// The stencil gradient layout's lane loops (core/dense_sampler_stencil_avx512.h, _avx2.h)
// against its portable loop (stencilSample, core/dense_sampler_stencil.h): on random
// volumes of every voxel type, shapes down to 2 voxels and single-voxel y or z axes,
// random windows (from the data, or narrower so that clamping happens; floats with NaN
// and ±Inf voxels), and random lanes that start and end outside the box, the AVX-512,
// AVX2 and portable paths give the same bits (the same operations in the same order;
// this file is built without FMA contraction, as renderer.cpp is). All three meet a
// float64 stencil (SPEC §2's numpy.gradient of s, divided by G, interpolated in double)
// within kReferenceTolerance.
#include "core/dense_sampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <random>

namespace ibatm {
namespace {

using Lanes = DenseSampler::Lanes;

/// s and ∇s/G are at most about 1; float rounding of the windowed voxels, the scales and
/// the interpolation: 1.2e-7 at worst on these volumes (recorded per case).
constexpr double kReferenceTolerance = 1e-6;

std::shared_ptr<RawGrid> randomGrid(VoxelType type, const std::array<int64_t, 3>& dims, std::mt19937& rng)
{
    auto g = std::make_shared<RawGrid>();
    g->dims = dims;
    g->type = type;
    const size_t n = g->voxelCount();
    g->data.resize(n * voxelTypeSize(type));
    std::byte* p = g->data.data();
    std::uniform_real_distribution<double> u(0, 1);
    const float specials[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                              -std::numeric_limits<float>::infinity()};
    for (size_t i = 0; i < n; ++i) {
        const double x = u(rng);
        switch (type) {
        case VoxelType::UInt8: { const uint8_t v = uint8_t(x * 255.99); std::memcpy(p + i, &v, 1); break; }
        case VoxelType::UInt16: { const uint16_t v = uint16_t(x * 65535.99); std::memcpy(p + 2 * i, &v, 2); break; }
        case VoxelType::Int16: { const int16_t v = int16_t(x * 65535.99 - 32768); std::memcpy(p + 2 * i, &v, 2); break; }
        case VoxelType::Float32: {
            // One voxel in 50 NaN or ±Inf (SPEC §1: NaN → 0, +Inf → 1, −Inf → 0).
            const float v = rng() % 50 == 0 ? specials[rng() % 3] : float(1000 + 3 * x);
            std::memcpy(p + 4 * i, &v, 4);
            break;
        }
        case VoxelType::Float64: { const double v = -5 + 2 * x; std::memcpy(p + 8 * i, &v, 8); break; }
        }
    }
    return g;
}

Lanes randomLanes(const std::array<int64_t, 3>& d, std::mt19937& rng)
{
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), dir(-1.5f, 1.5f);
    Lanes l;
    l.count = 1 + int(rng() % Lanes::kMax);
    for (int r = 0; r < Lanes::kMax; ++r) {
        l.bx[r] = unit(rng) * float(d[0] + 1) - 1.0f;
        l.by[r] = unit(rng) * float(d[1] + 1) - 1.0f;
        l.bz[r] = unit(rng) * float(d[2] + 1) - 1.0f;
        l.dx[r] = dir(rng), l.dy[r] = dir(rng), l.dz[r] = dir(rng);
        l.k[r] = int32_t(rng() % 40);
        if (r >= l.count) {  // idle lanes repeat lane 0
            l.bx[r] = l.bx[0], l.by[r] = l.by[0], l.bz[r] = l.bz[0];
            l.dx[r] = l.dx[0], l.dy[r] = l.dy[0], l.dz[r] = l.dz[0], l.k[r] = l.k[0];
        }
    }
    return l;
}

/// {s, ∇s/G} in float64 at lane r's sample i (its position rounded as the sampler rounds
/// it): SPEC §1's s at every voxel, SPEC §2's clamped central differences over
/// (i+ − i−)·h, divided by G, interpolated trilinearly.
std::array<double, 4> reference(const DenseField& f, const Lanes& l, int r, int i)
{
    const auto& d = f.geometry().dims;
    const auto& h = f.geometry().spacing;
    const float u = float(l.k[r] + i);
    const float p[3] = {l.bx[r] + u * l.dx[r], l.by[r] + u * l.dy[r], l.bz[r] + u * l.dz[r]};
    int64_t c[3];
    double t[3];
    for (int a = 0; a < 3; ++a) {
        const float x = std::min(std::max(p[a], 0.0f), float(d[a] - 1));
        c[a] = std::min<int64_t>(int64_t(x), d[a] > 1 ? d[a] - 2 : 0);
        t[a] = double(x - float(c[a]));
    }
    const double g = f.gradientMax();
    auto at = [&](int64_t x, int64_t y, int64_t z, int channel) {
        if (channel == 0) return f.valueDouble(x, y, z);
        const int a = channel - 1;
        int64_t lo[3] = {x, y, z}, hi[3] = {x, y, z};
        lo[a] = std::max<int64_t>(lo[a] - 1, 0);
        hi[a] = std::min<int64_t>(hi[a] + 1, d[a] - 1);
        if (hi[a] == lo[a] || g == 0) return 0.0;
        return (f.valueDouble(hi[0], hi[1], hi[2]) - f.valueDouble(lo[0], lo[1], lo[2])) /
               (double(hi[a] - lo[a]) * h[a] * g);
    };
    std::array<double, 4> out{};
    for (int channel = 0; channel < 4; ++channel)
        for (int e = 0; e < 8; ++e) {
            const int64_t x = std::min(c[0] + (e & 1), d[0] - 1), y = std::min(c[1] + (e >> 1 & 1), d[1] - 1),
                          z = std::min(c[2] + (e >> 2), d[2] - 1);
            const double w = (e & 1 ? t[0] : 1 - t[0]) * (e >> 1 & 1 ? t[1] : 1 - t[1]) * (e >> 2 ? t[2] : 1 - t[2]);
            out[size_t(channel)] += w * at(x, y, z, channel);
        }
    return out;
}

struct Case {
    VoxelType type;
    std::array<int64_t, 3> dims;
};

class StencilSampler : public testing::TestWithParam<Case> {};

TEST_P(StencilSampler, SimdLoopsHaveThePortableBitsAndMeetTheFloat64Stencil)
{
    const auto [type, dims] = GetParam();
    std::mt19937 rng(uint32_t(int(type) * 101 + dims[0] * 13 + dims[1] * 5 + dims[2]));
    double worst = 0;
    for (const bool narrow : {false, true}) {
        const auto raw = randomGrid(type, dims, rng);
        raw->spacing = {0.6 + 0.1 * double(rng() % 10), 0.6 + 0.1 * double(rng() % 10), 0.6 + 0.1 * double(rng() % 10)};
        std::optional<std::array<double, 2>> window;
        if (narrow) {
            DenseField full(raw, std::nullopt);
            const double lo = full.stats().dataMin, hi = full.stats().dataMax;
            window = std::array<double, 2>{lo + 0.3 * (hi - lo), lo + 0.8 * (hi - lo)};
        }
        DenseField field(raw, window);
        field.setGradientPolicy({GradientPolicy::Choice::Stencil, 0});
        field.computeGradients();
        ASSERT_EQ(field.gradientLayout(), GradientLayout::Stencil);
        const DenseSampler sampler(field);
        ASSERT_TRUE(sampler.supportsLanes());
        constexpr int kN = 20, kC = kN * Lanes::kMax;
        alignas(64) float fast[4][kC], portable[4][kC];
#if defined(__AVX2__)
        alignas(64) float avx2[4][kC];
#endif
        for (int trial = 0; trial < 60; ++trial) {
            const Lanes l = randomLanes(dims, rng);
            sampler.valuesAndGradientsAcross(l, kN, fast[0], fast[1], fast[2], fast[3]);
            sampler.valuesAndGradientsAcrossPortable(l, kN, portable[0], portable[1], portable[2], portable[3]);
#if defined(__AVX2__)
            if (sampler.supportsAvx2Lanes())
                sampler.valuesAndGradientsAcrossAvx2(l, kN, avx2[0], avx2[1], avx2[2], avx2[3]);
#endif
            for (int i = 0; i < kN; ++i)
                for (int r = 0; r < l.count; ++r) {
                    const int b = i * Lanes::kMax + r;
                    const std::array<double, 4> want = reference(field, l, r, i);
                    for (int c = 0; c < 4; ++c) {
                        ASSERT_EQ(std::memcmp(&fast[c][b], &portable[c][b], 4), 0)
                            << "channel " << c << " lane " << r << " sample " << i << ": " << fast[c][b] << " vs "
                            << portable[c][b];
#if defined(__AVX2__)
                        if (sampler.supportsAvx2Lanes()) {
                            ASSERT_EQ(std::memcmp(&avx2[c][b], &portable[c][b], 4), 0)
                                << "AVX2 channel " << c << " lane " << r << " sample " << i;
                        }
#endif
                        ASSERT_TRUE(std::isfinite(portable[c][b])) << "channel " << c;
                        worst = std::max(worst, std::abs(double(portable[c][b]) - want[size_t(c)]));
                    }
                }
        }
    }
    EXPECT_LE(worst, kReferenceTolerance) << voxelTypeName(type);
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", worst);
    RecordProperty("max_error_to_float64_stencil", text);
}

INSTANTIATE_TEST_SUITE_P(
    TypesAndShapes, StencilSampler,
    testing::Values(Case{VoxelType::UInt8, {17, 9, 5}}, Case{VoxelType::UInt8, {2, 3, 2}},
                    Case{VoxelType::UInt8, {6, 1, 7}}, Case{VoxelType::UInt16, {17, 9, 5}},
                    Case{VoxelType::UInt16, {64, 3, 40}}, Case{VoxelType::UInt16, {5, 6, 1}},
                    Case{VoxelType::Int16, {17, 9, 5}}, Case{VoxelType::Int16, {2, 2, 2}},
                    Case{VoxelType::Float32, {17, 9, 5}}, Case{VoxelType::Float32, {3, 1, 1}},
                    Case{VoxelType::Float64, {17, 9, 5}}, Case{VoxelType::Float64, {70, 6, 4}}));

}  // namespace
}  // namespace ibatm
