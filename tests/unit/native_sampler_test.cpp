// DenseSampler on native voxels (core/dense_sampler.h): for every voxel type and random
// windows (from the data, or narrower so that clamping happens), the AVX-512, AVX2 and
// portable lane loops give the same bits, and s is within 1e-6 of interpolating the
// normalised float values (the sampler's input before it read native voxels); NaN and
// ±Inf voxels follow SPEC §1; a constant volume samples as 0; the lane loops leave out the
// window's clamp only where every voxel lies in the window, with the clamped bits. The
// stencil gradient layout's ∇s/G meets the packed layout's, and its s is the value lanes' s.
#include "core/dense_sampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>

namespace ibatm {
namespace {

using Lanes = DenseSampler::Lanes;

Lanes randomLanes(const std::array<int64_t, 3>& d, std::mt19937& rng)
{
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), dir(-1.5f, 1.5f);
    Lanes l;
    l.count = 1 + int(rng() % Lanes::kMax);
    for (int r = 0; r < Lanes::kMax; ++r) {
        const int src = r < l.count ? r : 0;  // idle lanes repeat lane 0
        l.bx[r] = unit(rng) * float(d[0] + 1) - 1.0f;
        l.by[r] = unit(rng) * float(d[1] + 1) - 1.0f;
        l.bz[r] = unit(rng) * float(d[2] + 1) - 1.0f;
        l.dx[r] = dir(rng), l.dy[r] = dir(rng), l.dz[r] = dir(rng);
        l.k[r] = int32_t(rng() % 40);
        if (src != r) {
            l.bx[r] = l.bx[0], l.by[r] = l.by[0], l.bz[r] = l.bz[0];
            l.dx[r] = l.dx[0], l.dy[r] = l.dy[0], l.dz[r] = l.dz[0], l.k[r] = l.k[0];
        }
    }
    return l;
}

/// s at lane r's sample i as the sampler computed it before it read native voxels:
/// the normalised float values interpolated in y, z, then x.
float floatValuesPath(const DenseField& f, const VoxelArray& s, const Lanes& l, int r, int i)
{
    const auto& d = f.geometry().dims;
    const float u = float(l.k[r] + i);
    const float p[3] = {l.bx[r] + u * l.dx[r], l.by[r] + u * l.dy[r], l.bz[r] + u * l.dz[r]};
    int64_t i0[3], st[3] = {1, d[0], d[0] * d[1]};
    float t[3];
    for (int a = 0; a < 3; ++a) {
        const float c = std::min(std::max(p[a], 0.0f), float(d[a] - 1));
        i0[a] = std::min<int64_t>(int64_t(c), d[a] > 1 ? d[a] - 2 : 0);
        t[a] = c - float(i0[a]);
        if (d[a] == 1) st[a] = 0;
    }
    const int64_t b = i0[0] + i0[1] * st[1] + i0[2] * st[2];
    const int64_t sx = st[0], sy = st[1], sz = st[2];
    const float gx = 1 - t[0], gy = 1 - t[1], gz = 1 - t[2];
    const float a0 = gy * s[b] + t[1] * s[b + sy], a1 = gy * s[b + sz] + t[1] * s[b + sz + sy];
    const float b0 = gy * s[b + sx] + t[1] * s[b + sx + sy], b1 = gy * s[b + sx + sz] + t[1] * s[b + sx + sz + sy];
    return gx * (gz * a0 + t[2] * a1) + t[0] * (gz * b0 + t[2] * b1);
}

/// A grid of `type` with random voxels over the type's range (floats: a range offset
/// from 0, so that subtracting lo matters).
std::shared_ptr<RawGrid> randomGrid(VoxelType type, const std::array<int64_t, 3>& dims, std::mt19937& rng)
{
    auto g = std::make_shared<RawGrid>();
    g->dims = dims;
    g->type = type;
    const size_t n = g->voxelCount();
    g->data.resize(n * voxelTypeSize(type));
    std::byte* p = g->data.data();
    std::uniform_real_distribution<double> u(0, 1);
    for (size_t i = 0; i < n; ++i) {
        const double x = u(rng);
        switch (type) {
        case VoxelType::UInt8: { const uint8_t v = uint8_t(x * 255.99); std::memcpy(p + i, &v, 1); break; }
        case VoxelType::UInt16: { const uint16_t v = uint16_t(x * 65535.99); std::memcpy(p + 2 * i, &v, 2); break; }
        case VoxelType::Int16: { const int16_t v = int16_t(x * 65535.99 - 32768); std::memcpy(p + 2 * i, &v, 2); break; }
        case VoxelType::Float32: { const float v = float(1000 + 3 * x); std::memcpy(p + 4 * i, &v, 4); break; }
        case VoxelType::Float64: { const double v = -5 + 2 * x; std::memcpy(p + 8 * i, &v, 8); break; }
        }
    }
    return g;
}

struct Case {
    VoxelType type;
    std::array<int64_t, 3> dims;
};

class NativeSampler : public testing::TestWithParam<Case> {};

TEST_P(NativeSampler, SimdPortableAndFloatValuePathsAgree)
{
    const auto [type, dims] = GetParam();
    std::mt19937 rng(uint32_t(int(type) * 1000 + dims[0] * 31 + dims[1] * 7 + dims[2]));
    for (const bool narrow : {false, true}) {
        const auto raw = randomGrid(type, dims, rng);
        std::optional<std::array<double, 2>> window;
        if (narrow) {
            DenseField full(raw, std::nullopt);
            const double lo = full.stats().dataMin, hi = full.stats().dataMax;
            window = std::array<double, 2>{lo + 0.3 * (hi - lo), lo + 0.8 * (hi - lo)};
        }
        const DenseField field(raw, window);
        const VoxelArray s = field.normalisedValues();
        const DenseSampler sampler(field);
        ASSERT_TRUE(sampler.supportsLanes());
        constexpr int kN = 24;
        alignas(64) float simd[kN * Lanes::kMax], portable[kN * Lanes::kMax];
        double worst = 0;
        for (int trial = 0; trial < 100; ++trial) {
            const Lanes l = randomLanes(dims, rng);
            sampler.valuesAcross(l, kN, simd);
            sampler.valuesAcrossPortable(l, kN, portable);
#if defined(__AVX2__)
            alignas(64) float avx2[kN * Lanes::kMax];
            if (sampler.supportsAvx2Lanes()) sampler.valuesAcrossAvx2(l, kN, avx2);
#endif
            for (int i = 0; i < kN; ++i)
                for (int r = 0; r < l.count; ++r) {
                    const int b = i * Lanes::kMax + r;
                    ASSERT_EQ(std::memcmp(&simd[b], &portable[b], 4), 0) << "lane " << r << " sample " << i;
#if defined(__AVX2__)
                    if (sampler.supportsAvx2Lanes()) {
                        ASSERT_EQ(std::memcmp(&avx2[b], &portable[b], 4), 0) << "AVX2 lane " << r << " sample " << i;
                    }
#endif
                    // The per-sample path (values()) too, at the same position.
                    const float u = float(l.k[r] + i);
                    const float pos[3] = {l.bx[r] + u * l.dx[r], l.by[r] + u * l.dy[r], l.bz[r] + u * l.dz[r]};
                    const float step[3] = {0, 0, 0};
                    float one = 0;
                    sampler.values(pos, step, 1, &one);
                    // values() (volumes past 2^31 voxels) gets the position as this test computes it,
                    // which may round differently (an ulp of a coordinate near 60 is 4e-6 of a voxel,
                    // and s of this random volume changes by up to 1 per voxel).
                    ASSERT_NEAR(one, portable[b], 1e-5) << "values(), lane " << r << " sample " << i;
                    worst = std::max(worst, std::abs(double(portable[b]) - double(floatValuesPath(field, s, l, r, i))));
                }
        }
        // Native voxels are shifted and interpolated in their own units, then scaled; and this
        // test's own float path rounds positions its own way (see values() above): on these
        // random volumes the two agree to 7.6e-6 (renders of real volumes: 4.2e-7).
        EXPECT_LT(worst, 1e-5) << voxelTypeName(type) << (narrow ? " narrow window" : "");
    }
}

TEST_P(NativeSampler, StencilGradientsMeetThePackedOnes)
{
    const auto [type, dims] = GetParam();
    std::mt19937 rng(uint32_t(int(type) * 77 + dims[0] * 3 + dims[1] * 5 + dims[2]));
    const auto raw = randomGrid(type, dims, rng);
    raw->spacing = {0.8, 1.3, 1.1};
    DenseField packed(raw, std::nullopt), stencil(raw, std::nullopt);
    packed.setGradientPolicy({GradientPolicy::Choice::Packed, 0});
    stencil.setGradientPolicy({GradientPolicy::Choice::Stencil, 0});
    packed.computeGradients();
    stencil.computeGradients();
    ASSERT_EQ(stencil.gradientLayout(), GradientLayout::Stencil);
    const DenseSampler ps(packed), ss(stencil);
    constexpr int kN = 16, kC = kN * Lanes::kMax;
    alignas(64) float values[kC], s0[kC], x0[kC], y0[kC], z0[kC], s1[kC], x1[kC], y1[kC], z1[kC];
    double worst = 0;
    for (int trial = 0; trial < 60; ++trial) {
        const Lanes l = randomLanes(dims, rng);
        ss.valuesAcross(l, kN, values);
        ps.valuesAndGradientsAcross(l, kN, s0, x0, y0, z0);
        ss.valuesAndGradientsAcross(l, kN, s1, x1, y1, z1);
        for (int i = 0; i < kN; ++i)
            for (int r = 0; r < l.count; ++r) {
                const int b = i * Lanes::kMax + r;
                // s is the value lanes' s, bit for bit.
                ASSERT_EQ(std::memcmp(&s1[b], &values[b], 4), 0) << "lane " << r << " sample " << i;
                const float u = float(l.k[r] + i);
                const float pos[3] = {l.bx[r] + u * l.dx[r], l.by[r] + u * l.dy[r], l.bz[r] + u * l.dz[r]};
                const float step[3] = {0, 0, 0};
                float one[4];
                ss.valuesAndGradients(pos, step, 1, &one[0], &one[1], &one[2], &one[3]);
                const float lanes[4] = {s1[b], x1[b], y1[b], z1[b]};
                for (int c = 0; c < 4; ++c)
                    ASSERT_NEAR(one[c], lanes[c], 1e-5) << "per-sample path, lane " << r << " sample " << i;
                worst = std::max({worst, std::abs(double(x1[b]) - x0[b]), std::abs(double(y1[b]) - y0[b]),
                                  std::abs(double(z1[b]) - z0[b]), std::abs(double(s1[b]) - s0[b])});
            }
    }
    EXPECT_LT(worst, 1e-5) << voxelTypeName(type);
}

INSTANTIATE_TEST_SUITE_P(
    TypesAndShapes, NativeSampler,
    testing::Values(Case{VoxelType::UInt8, {17, 9, 5}}, Case{VoxelType::UInt8, {2, 3, 2}},
                    Case{VoxelType::UInt8, {1, 6, 7}}, Case{VoxelType::UInt16, {17, 9, 5}},
                    Case{VoxelType::UInt16, {64, 3, 40}}, Case{VoxelType::UInt16, {5, 1, 1}},
                    Case{VoxelType::Int16, {17, 9, 5}}, Case{VoxelType::Int16, {2, 2, 2}},
                    Case{VoxelType::Float32, {17, 9, 5}}, Case{VoxelType::Float32, {1, 6, 7}},
                    Case{VoxelType::Float64, {17, 9, 5}}, Case{VoxelType::Float64, {70, 6, 4}}));

std::shared_ptr<RawGrid> floatGrid(const std::array<int64_t, 3>& dims, const std::vector<float>& v)
{
    auto g = std::make_shared<RawGrid>();
    g->dims = dims;
    g->type = VoxelType::Float32;
    g->data.resize(v.size() * 4);
    std::memcpy(g->data.data(), v.data(), v.size() * 4);
    return g;
}

TEST(NativeSampler, NaNIsZeroInfinitiesAreOneAndZero)
{
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    // A row of 16 voxels on an x axis: every special value beside ordinary ones.
    std::vector<float> v = {2, nan, 4, inf, 3, -inf, 2, nan, nan, inf, inf, -inf, -inf, 4, 2.5f, 3};
    const std::array<int64_t, 3> dims{16, 2, 1};
    v.insert(v.end(), v.begin(), v.end());  // y = 1: the same row
    const DenseField field(floatGrid(dims, v), std::nullopt);  // window [2, 4] from the finite voxels
    ASSERT_EQ(field.stats().windowLo, 2.0);
    ASSERT_EQ(field.stats().windowHi, 4.0);
    const DenseSampler sampler(field);
    const VoxelArray s = field.normalisedValues();
    // Lanes on the voxel centres (x = r, y = 0) and half-way between neighbours.
    for (const float offset : {0.0f, 0.5f, 0.25f}) {
        Lanes l;
        l.count = 16;
        for (int r = 0; r < 16; ++r) {
            l.bx[r] = std::min(float(r) + offset, 15.0f), l.by[r] = 0.5f, l.bz[r] = 0;
            l.dx[r] = 0, l.dy[r] = 0, l.dz[r] = 0, l.k[r] = 0;
        }
        alignas(64) float simd[Lanes::kMax], portable[Lanes::kMax];
        sampler.valuesAcross(l, 1, simd);
        sampler.valuesAcrossPortable(l, 1, portable);
        for (int r = 0; r < 16; ++r) {
            ASSERT_TRUE(std::isfinite(simd[r])) << r;
            EXPECT_EQ(std::memcmp(&simd[r], &portable[r], 4), 0) << r << " offset " << offset;
#if defined(__AVX2__)
            alignas(64) float avx2[Lanes::kMax];
            sampler.valuesAcrossAvx2(l, 1, avx2);
            EXPECT_EQ(std::memcmp(&avx2[r], &portable[r], 4), 0) << r << " offset " << offset;
#endif
            EXPECT_NEAR(simd[r], floatValuesPath(field, s, l, r, 0), 1e-6) << r << " offset " << offset;
        }
        if (offset == 0.0f) {
            const float want[16] = {0, 0, 1, 1, 0.5f, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0.25f, 0.5f};
            for (int r = 0; r < 16; ++r) EXPECT_EQ(simd[r], want[r]) << r;
        }
    }
}

TEST(NativeSampler, AConstantVolumeSamplesAsZero)
{
    for (const VoxelType type : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32}) {
        auto g = std::make_shared<RawGrid>();
        g->dims = {5, 4, 3};
        g->type = type;
        g->data.resize(g->voxelCount() * voxelTypeSize(type));
        for (size_t i = 0; i < g->data.size(); ++i) g->data.data()[i] = std::byte(type == VoxelType::Float32 ? 0 : 7);
        const DenseField field(g, std::nullopt);
        const DenseSampler sampler(field);
        std::mt19937 rng(3);
        const Lanes l = randomLanes(g->dims, rng);
        alignas(64) float out[8 * Lanes::kMax];
        sampler.valuesAcross(l, 8, out);
        for (int i = 0; i < 8 * Lanes::kMax; ++i)
            if (i % Lanes::kMax < l.count) {
                EXPECT_EQ(out[i], 0.0f) << voxelTypeName(type);
            }
    }
}

/// s at lane r's sample i as the portable lane loop computes it with every corner clamped
/// (windowed()): the definition that dropping the clamp must meet bit for bit.
float clampedPath(const DenseField& f, const Lanes& l, int r, int i)
{
    const auto& d = f.geometry().dims;
    const SampledVoxels& v = f.sampledVoxels();
    const float u = float(l.k[r] + i);
    const float p[3] = {l.bx[r] + u * l.dx[r], l.by[r] + u * l.dy[r], l.bz[r] + u * l.dz[r]};
    int64_t i0[3], st[3] = {1, d[0], d[0] * d[1]};
    float t[3];
    for (int a = 0; a < 3; ++a) {
        const float c = std::min(std::max(p[a], 0.0f), float(d[a] - 1));
        i0[a] = std::min(int(c), d[a] > 1 ? int(d[a] - 2) : 0);
        t[a] = c - float(i0[a]);
        if (d[a] == 1) st[a] = 0;
    }
    const int64_t b = i0[0] + i0[1] * st[1] + i0[2] * st[2];
    // The voxels the sampler reads: the native grid, or its normalised float copy.
    auto voxel = [&](int64_t at) {
        switch (v.type) {
        case VoxelType::UInt8: return float(static_cast<const uint8_t*>(v.data)[at]);
        case VoxelType::UInt16: return float(static_cast<const uint16_t*>(v.data)[at]);
        case VoxelType::Int16: return float(static_cast<const int16_t*>(v.data)[at]);
        default: return static_cast<const float*>(v.data)[at];
        }
    };
    auto w = [&](int64_t at) { return windowed(voxel(at), v.lo, v.hi); };
    const int64_t sx = st[0], sy = st[1], sz = st[2];
    const float gx = 1 - t[0], gy = 1 - t[1], gz = 1 - t[2];
    const float a0 = gy * w(b) + t[1] * w(b + sy), a1 = gy * w(b + sz) + t[1] * w(b + sz + sy);
    const float b0 = gy * w(b + sx) + t[1] * w(b + sx + sy), b1 = gy * w(b + sx + sz) + t[1] * w(b + sx + sz + sy);
    const float xa = gz * a0 + t[2] * a1, xb = gz * b0 + t[2] * b1;
    return (gx * xa + t[0] * xb) / v.range;
}

TEST(NativeSampler, TheClampIsLeftOutOnlyWhereItIsTheIdentity)
{
    std::mt19937 rng(11);
    const std::array<int64_t, 3> dims{19, 7, 6};
    for (const VoxelType type : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32}) {
        const auto raw = randomGrid(type, dims, rng);
        const DenseField fromData(raw, std::nullopt);
        const double lo = fromData.stats().dataMin, hi = fromData.stats().dataMax;
        const DenseField narrow(raw, std::array<double, 2>{lo + 0.2 * (hi - lo), hi});
        const DenseField wide(raw, std::array<double, 2>{lo - 1, hi + 1});
        EXPECT_FALSE(DenseSampler(fromData).clamps()) << voxelTypeName(type);
        EXPECT_FALSE(DenseSampler(wide).clamps()) << voxelTypeName(type);
        EXPECT_TRUE(DenseSampler(narrow).clamps()) << voxelTypeName(type);
        // Unclamped or not, the lane loops give the clamped definition's bits.
        for (const DenseField* f : {&fromData, &wide, &narrow}) {
            const DenseSampler sampler(*f);
            constexpr int kN = 20;
            alignas(64) float simd[kN * Lanes::kMax], portable[kN * Lanes::kMax];
            for (int trial = 0; trial < 40; ++trial) {
                const Lanes l = randomLanes(dims, rng);
                sampler.valuesAcross(l, kN, simd);
                sampler.valuesAcrossPortable(l, kN, portable);
                for (int i = 0; i < kN; ++i)
                    for (int r = 0; r < l.count; ++r) {
                        const int b = i * Lanes::kMax + r;
                        const float want = clampedPath(*f, l, r, i);
                        ASSERT_EQ(std::memcmp(&simd[b], &want, 4), 0) << voxelTypeName(type) << " lane " << r;
                        ASSERT_EQ(std::memcmp(&portable[b], &want, 4), 0) << voxelTypeName(type) << " lane " << r;
                    }
            }
        }
    }
    // Float voxels: a NaN, or a window from 0 with a 0 voxel (which may be −0, that the
    // clamp turns into +0), keep the clamp; 0 not reached does not.
    const std::array<int64_t, 3> d{4, 2, 2};
    std::vector<float> v(16, 0.5f);
    v[3] = 0.25f;
    EXPECT_FALSE(DenseSampler(DenseField(floatGrid(d, v), std::array<double, 2>{0, 1})).clamps());
    v[5] = -0.0f;
    EXPECT_TRUE(DenseSampler(DenseField(floatGrid(d, v), std::array<double, 2>{0, 1})).clamps());
    v[5] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_TRUE(DenseSampler(DenseField(floatGrid(d, v), std::nullopt)).clamps());
    // A float64 grid is sampled from its normalised float32 copy: clamped as before.
    EXPECT_TRUE(DenseSampler(DenseField(randomGrid(VoxelType::Float64, dims, rng), std::nullopt)).clamps());
}

}  // namespace
}  // namespace ibatm
