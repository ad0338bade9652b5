// The lane samplers of core/dense_sampler.h: the SIMD paths (AVX-512, AVX2; values and gradients) give the
// portable path's bits, values with and without gradients agree to 1e-6, and both match a float64
// trilinear interpolation of the voxels on random volumes and positions.
#include "core/dense_sampler.h"
#include "core/generators.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>

namespace ibatm {
namespace {

using Lanes = DenseSampler::Lanes;

/// Random lanes: positions anywhere in (and a little outside) the box, any direction.
Lanes randomLanes(const std::array<int64_t, 3>& d, std::mt19937& rng)
{
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), dir(-1.5f, 1.5f);
    Lanes l;
    l.count = 1 + int(rng() % Lanes::kMax);
    for (int r = 0; r < Lanes::kMax; ++r) {
        const int src = r < l.count ? r : 0;  // idle lanes repeat lane 0
        if (src != r) {
            l.bx[r] = l.bx[0], l.by[r] = l.by[0], l.bz[r] = l.bz[0];
            l.dx[r] = l.dx[0], l.dy[r] = l.dy[0], l.dz[r] = l.dz[0], l.k[r] = l.k[0];
            continue;
        }
        l.bx[r] = unit(rng) * float(d[0] + 1) - 1.0f;
        l.by[r] = unit(rng) * float(d[1] + 1) - 1.0f;
        l.bz[r] = unit(rng) * float(d[2] + 1) - 1.0f;
        l.dx[r] = dir(rng), l.dy[r] = dir(rng), l.dz[r] = dir(rng);
        l.k[r] = int32_t(rng() % 40);
    }
    return l;
}

/// Trilinear interpolation in double, at a clamped float position, of the field's
/// values (channel 0) or of component c − 1 of ∇s/G (channel c).
double trilinear(const DenseField& f, double x, double y, double z, int channel = 0)
{
    const auto& d = f.geometry().dims;
    const double p[3] = {x, y, z};
    int64_t i0[3], i1[3];
    double t[3];
    for (int a = 0; a < 3; ++a) {
        const double c = std::clamp(p[a], 0.0, double(d[a] - 1));
        i0[a] = std::min<int64_t>(int64_t(c), std::max<int64_t>(d[a] - 2, 0));
        i1[a] = std::min<int64_t>(i0[a] + 1, d[a] - 1);
        t[a] = c - double(i0[a]);
    }
    auto v = [&](int64_t i, int64_t j, int64_t k) {
        return double(channel == 0 ? f.normalisedValue(size_t(i + d[0] * (j + d[1] * k)))
                                   : f.gradientComponent(i, j, k, channel - 1));
    };
    double r = 0;
    for (int c = 0; c < 8; ++c) {
        const double w = (c & 1 ? t[0] : 1 - t[0]) * (c & 2 ? t[1] : 1 - t[1]) * (c & 4 ? t[2] : 1 - t[2]);
        r += w * v(c & 1 ? i1[0] : i0[0], c & 2 ? i1[1] : i0[1], c & 4 ? i1[2] : i0[2]);
    }
    return r;
}

class DenseSamplerLanes : public testing::TestWithParam<std::array<int64_t, 3>> {};

TEST_P(DenseSamplerLanes, SimdPortableGradientAndFloat64PathsAgree)
{
    const auto dims = GetParam();
    auto raw = std::make_shared<RawGrid>(makeNoise(dims, 7));
    DenseField field(raw, std::nullopt);
    field.computeGradients();
    const DenseSampler sampler(field);
    ASSERT_TRUE(sampler.supportsLanes());
    std::mt19937 rng(uint32_t(dims[0] * 131 + dims[1] * 17 + dims[2]));
    constexpr int kN = 24;
    alignas(64) float simd[kN * Lanes::kMax], portable[kN * Lanes::kMax];
    alignas(64) float s[kN * Lanes::kMax], gx[kN * Lanes::kMax], gy[kN * Lanes::kMax], gz[kN * Lanes::kMax];
    alignas(64) float ps[kN * Lanes::kMax], pgx[kN * Lanes::kMax], pgy[kN * Lanes::kMax], pgz[kN * Lanes::kMax];
    double worst = 0, worstGradient = 0;
    for (int trial = 0; trial < 200; ++trial) {
        const Lanes l = randomLanes(dims, rng);
        sampler.valuesAcross(l, kN, simd);
        sampler.valuesAcrossPortable(l, kN, portable);
#if defined(__AVX2__)
        // The AVX2 loop, which only CPUs without AVX-512 take, is held to the same bits.
        if (sampler.supportsAvx2Lanes()) {
            alignas(64) float avx2[kN * Lanes::kMax];
            sampler.valuesAcrossAvx2(l, kN, avx2);
            for (int i = 0; i < kN; ++i)
                for (int r = 0; r < l.count; ++r)
                    ASSERT_EQ(std::memcmp(&avx2[i * Lanes::kMax + r], &portable[i * Lanes::kMax + r], 4), 0)
                        << "AVX2, lane " << r << " sample " << i;
        }
#endif
        sampler.valuesAndGradientsAcross(l, kN, s, gx, gy, gz);
        sampler.valuesAndGradientsAcrossPortable(l, kN, ps, pgx, pgy, pgz);
#if defined(__AVX2__)
        if (sampler.supportsAvx2Lanes()) {
            alignas(64) float as[kN * Lanes::kMax], agx[kN * Lanes::kMax], agy[kN * Lanes::kMax],
                agz[kN * Lanes::kMax];
            sampler.valuesAndGradientsAcrossAvx2(l, kN, as, agx, agy, agz);
            for (int i = 0; i < kN; ++i)
                for (int r = 0; r < l.count; ++r) {
                    const int b = i * Lanes::kMax + r;
                    for (const auto& [avx2, reference] :
                         {std::pair{as, ps}, std::pair{agx, pgx}, std::pair{agy, pgy}, std::pair{agz, pgz}})
                        ASSERT_EQ(std::memcmp(&avx2[b], &reference[b], 4), 0)
                            << "AVX2 gradients, lane " << r << " sample " << i;
                }
        }
#endif
        for (int i = 0; i < kN; ++i)
            for (int r = 0; r < l.count; ++r) {
                const int b = i * Lanes::kMax + r;
                ASSERT_EQ(std::memcmp(&simd[b], &portable[b], 4), 0) << "lane " << r << " sample " << i;
                // s from the packed records (normalised before interpolation) and from the
                // native voxels (after) differ by rounding only.
                ASSERT_NEAR(s[b], portable[b], 1e-6) << "lane " << r << " sample " << i;
                ASSERT_EQ(std::memcmp(&ps[b], &s[b], 4), 0) << "lane " << r << " sample " << i;
                for (const auto& [simdG, portableG] : {std::pair{gx, pgx}, std::pair{gy, pgy}, std::pair{gz, pgz}})
                    ASSERT_EQ(std::memcmp(&simdG[b], &portableG[b], 4), 0) << "lane " << r << " sample " << i;
                const float u = float(l.k[r] + i);
                const double ref = trilinear(field, l.bx[r] + u * l.dx[r], l.by[r] + u * l.dy[r], l.bz[r] + u * l.dz[r]);
                worst = std::max(worst, std::abs(double(portable[b]) - ref));
                const float* g[3] = {pgx, pgy, pgz};
                for (int c = 0; c < 3; ++c) {
                    const double gRef = trilinear(field, l.bx[r] + u * l.dx[r], l.by[r] + u * l.dy[r],
                                                  l.bz[r] + u * l.dz[r], 1 + c);
                    worstGradient = std::max(worstGradient, std::abs(double(g[c][b]) - gRef));
                }
            }
    }
    // Values and components of ∇s/G are in [-1, 1]; float interpolation rounds each of
    // seven lerps once.
    EXPECT_LT(worst, 1e-6);
    EXPECT_LT(worstGradient, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Shapes, DenseSamplerLanes,
                         testing::Values(std::array<int64_t, 3>{17, 9, 5}, std::array<int64_t, 3>{1, 6, 7},
                                         std::array<int64_t, 3>{5, 1, 1}, std::array<int64_t, 3>{2, 2, 2},
                                         std::array<int64_t, 3>{64, 3, 40},
                                         // padded rows and slabs (packedStridesFor)
                                         std::array<int64_t, 3>{70, 66, 4}));

}  // namespace
}  // namespace ibatm
