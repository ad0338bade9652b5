// Tests for core/head_phantom.h: the head phantom's anatomy, labels, thickness, band limit
// and noise, and its generator keys (core/generators.h).
#include "core/errors.h"
#include "core/generators.h"
#include "core/head_phantom.h"
#include "core/param_dict.h"

#include "tests/unit/volume_test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ibatm {
namespace {

using test::contains;

ParamDict volumeDict(const std::string& yaml)
{
    return ParamDict(YAML::Load(yaml), std::make_shared<ConfigOrigin>(ConfigOrigin{"test.yaml", {}}), "volume");
}

/// One row of voxels along x through y = z = 0 (a 1 × 1 grid in y, z has coordinate 0),
/// blurred as a cube of `n`³ would be.
std::vector<double> rowAlongX(int64_t n, HeadPhantomOutput output = HeadPhantomOutput::Intensity, double noise = 0)
{
    HeadPhantomOptions o;
    o.output = output;
    o.noise = noise;
    const RawGrid g = makeHeadPhantom({n, 1, 1}, o);
    std::vector<double> v(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) v[size_t(i)] = g.at(size_t(i));
    return v;
}

TEST(HeadPhantomTest, LabelsAtTheCentresOfItsStructures)
{
    EXPECT_EQ(headPhantomLabel(0.99, 0.99, 0.99), kHeadAir);
    EXPECT_EQ(headPhantomLabel(0.69, 0, 0), kHeadSoftTissue);
    EXPECT_EQ(headPhantomLabel(0.61, 0, 0), kHeadBone);
    EXPECT_EQ(headPhantomLabel(-0.17, -0.52, -0.48), kHeadSinus);   // maxillary
    EXPECT_EQ(headPhantomLabel(0.17, -0.52, -0.48), kHeadSinus);
    EXPECT_EQ(headPhantomLabel(0, -0.58, -0.30), kHeadSinus);       // frontal
    EXPECT_EQ(headPhantomLabel(0, -0.36, -0.36), kHeadSinus);       // sphenoid
    EXPECT_EQ(headPhantomLabel(0, 0.75, 0.12), kHeadCsf);
    EXPECT_EQ(headPhantomLabel(0.48, 0.04, 0.12), kHeadGreyMatter);
    EXPECT_EQ(headPhantomLabel(0, 0.06, 0.0), kHeadWhiteMatter);
    EXPECT_EQ(headPhantomLabel(-0.10, 0.04, 0.16), kHeadVentricle);
    EXPECT_EQ(headPhantomLabel(0.24, 0.30, 0.30), kHeadCalcification);
    ASSERT_EQ(headLabelNames().size(), size_t(kHeadCalcification) + 1);
    EXPECT_EQ(headLabelNames()[kHeadSinus], "sinus");
}

TEST(HeadPhantomTest, ValuesFarFromBoundariesAreTheLayersValues)
{
    const double sigma = 2.0 / 127;
    EXPECT_EQ(headPhantomValue(0.99, 0.99, 0.99, sigma), 0.0);
    EXPECT_NEAR(headPhantomValue(-0.17, -0.52, -0.48, sigma), 0.0, 1e-9);  // sinus: air
    EXPECT_NEAR(headPhantomValue(0, 0.06, 0.0, sigma), 0.52, 1e-6);        // white matter
    // Mid-shell the vault is 3.2 σ from either surface: within the erfc tail, 1e-3.
    EXPECT_NEAR(headPhantomValue(0.61, 0, 0, sigma), 0.80, 1e-3);
    // The calcification's radius is 2.2 σ: its blurred centre is still within 1 %.
    EXPECT_NEAR(headPhantomValue(0.24, 0.30, 0.30, sigma), 1.0, 0.01);
    // The painter's order: every value in [0, 1].
    for (double x = -1; x <= 1; x += 0.05)
        for (double y = -1; y <= 1; y += 0.1)
            for (double z = -1; z <= 1; z += 0.1) {
                const double v = headPhantomValue(x, y, z, sigma);
                ASSERT_GE(v, 0.0);
                ASSERT_LE(v, 1.0);
            }
}

TEST(HeadPhantomTest, SkullIsSeveralVoxelsThickAt128)
{
    // Through the centre along x, the shell of bone on each side.
    const auto labels = rowAlongX(128, HeadPhantomOutput::Labels);
    int left = 0, right = 0;
    for (size_t i = 0; i < 64; ++i) left += labels[i] == double(kHeadBone);
    for (size_t i = 64; i < 128; ++i) right += labels[i] == double(kHeadBone);
    EXPECT_GE(left, 6);
    EXPECT_GE(right, 6);
    EXPECT_LE(left, 8);
    // The mask of the default structures (sinus) is 0/1 and holds the sinuses' voxels.
    HeadPhantomOptions o;
    o.output = HeadPhantomOutput::Mask;
    const RawGrid m = makeHeadPhantom({32, 32, 32}, o);
    int64_t ones = 0;
    for (size_t i = 0; i < m.voxelCount(); ++i) {
        ASSERT_TRUE(m.at(i) == 0.0 || m.at(i) == 1.0);
        ones += m.at(i) == 1.0;
    }
    EXPECT_GT(ones, 50);
}

TEST(HeadPhantomTest, BoundariesAreBandLimited)
{
    // A Gaussian-blurred step of height H with σ = 1 voxel changes by at most
    // H / (σ √(2π)) ≈ 0.40 H between neighbouring voxels; the largest step here is bone
    // to air, 0.88. An unblurred step would jump by all of it.
    for (const int64_t n : {64, 128}) {
        const auto v = rowAlongX(n);
        double jump = 0;
        for (size_t i = 1; i < v.size(); ++i) jump = std::max(jump, std::abs(v[i] - v[i - 1]));
        EXPECT_LT(jump, 0.40 * 0.88 + 0.01) << n;
        EXPECT_GT(jump, 0.1) << n;  // the boundaries are there
    }
    // Beyond 128³ σ is the same in [-1, 1] units: at 256 a voxel step is half as large.
    const auto v = rowAlongX(256);
    double jump = 0;
    for (size_t i = 1; i < v.size(); ++i) jump = std::max(jump, std::abs(v[i] - v[i - 1]));
    EXPECT_LT(jump, 0.20 * 0.88 + 0.01);
    // And 256 sampled at 128's nodes (every other one; 255 / 127 does not align exactly,
    // so compare at the shared coordinates of the analytic function).
    for (int i = 0; i < 128; ++i) {
        const double x = -1 + 2.0 * i / 127;
        EXPECT_NEAR(headPhantomValue(x, 0, 0, 2.0 / 127), rowAlongX(128)[size_t(i)], 1e-6);
        if (i > 4) break;  // a few: the row is recomputed each time
    }
}

TEST(HeadPhantomTest, NoiseIsSeededAndHasTheGivenDeviation)
{
    const auto clean = rowAlongX(4096);
    const auto noisy = rowAlongX(4096, HeadPhantomOutput::Intensity, 0.1);
    double sum = 0, sum2 = 0;
    for (size_t i = 0; i < clean.size(); ++i) {
        const double d = noisy[i] - clean[i];
        sum += d;
        sum2 += d * d;
    }
    const double n = double(clean.size());
    EXPECT_NEAR(sum / n, 0.0, 0.01);
    EXPECT_NEAR(std::sqrt(sum2 / n), 0.1, 0.006);
    EXPECT_EQ(noisy, rowAlongX(4096, HeadPhantomOutput::Intensity, 0.1));  // deterministic
    EXPECT_EQ(headPhantomNoise(1, 5), headPhantomNoise(1, 5));
    EXPECT_NE(headPhantomNoise(1, 5), headPhantomNoise(2, 5));
    EXPECT_TRUE(std::isfinite(headPhantomNoise(0, 0)));
    // Labels do not see the noise.
    HeadPhantomOptions o;
    o.output = HeadPhantomOutput::Labels;
    o.noise = 0.5;
    const RawGrid a = makeHeadPhantom({8, 8, 8}, o);
    o.noise = 0;
    EXPECT_EQ(a.data, makeHeadPhantom({8, 8, 8}, o).data);
}

TEST(HeadPhantomTest, GeneratorKeys)
{
    std::string description;
    ParamDict byDefault = volumeDict("{generator: head_phantom, size: 8}");
    const RawGrid g = generateVolume("head_phantom", byDefault, description);
    EXPECT_EQ(g.dims, (std::array<int64_t, 3>{8, 8, 8}));
    EXPECT_TRUE(contains(description, "head_phantom 8x8x8")) << description;

    ParamDict mask = volumeDict("{generator: head_phantom, size: 8, output: mask, structures: [bone, sinus]}");
    const RawGrid m = generateVolume("head_phantom", mask, description);
    ParamDict labels = volumeDict("{generator: head_phantom, size: 8, output: labels}");
    const RawGrid l = generateVolume("head_phantom", labels, description);
    for (size_t i = 0; i < m.voxelCount(); ++i)
        EXPECT_EQ(m.at(i), (l.at(i) == double(kHeadBone) || l.at(i) == double(kHeadSinus)) ? 1.0 : 0.0);

    const auto error = [&](const std::string& yaml) {
        ParamDict v = volumeDict(yaml);
        try {
            generateVolume("head_phantom", v, description);
        } catch (const ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_TRUE(contains(error("{size: 4, structures: [sinus]}"), "needs output: mask"));
    EXPECT_TRUE(contains(error("{size: 4, output: mask, structures: [sinuses]}"), "is not a label"));
    EXPECT_TRUE(contains(error("{size: 4, noise: -1}"), "volume.noise"));
    EXPECT_TRUE(contains(error("{size: 4, blur: 100}"), "volume.blur"));
    EXPECT_TRUE(contains(error("{size: 4, output: stuff}"), "volume.output"));
}

}  // namespace
}  // namespace ibatm
