// Tests for experiments/claims/: the boundary contrast of a footprint's outline and the
// second temporal difference of a sequence (flicker_raw).
#include "core/errors.h"
#include "experiments/claims/boundary_contrast.h"
#include "experiments/claims/sequence_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ibatm {
namespace {

/// A grey image: `inside` within radius r of the centre, else `outside`.
Image disc(int size, double r, float inside, float outside)
{
    Image img(size, size, 1);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            img.at(x, y, 0) = std::hypot(x - size / 2.0, y - size / 2.0) <= r ? inside : outside;
    return img;
}

TEST(BoundaryContrastTest, ZeroWhereTheImageIgnoresTheStructure)
{
    const Image footprint = disc(64, 12, 1, 0);
    const BoundaryContrast c = boundaryContrast(Image(64, 64, 3, 0.5f), footprint);
    EXPECT_GT(c.outlinePixels, 40);
    EXPECT_EQ(c.contrast, 0.0);
    EXPECT_EQ(c.step, 0.0);
    // No footprint: nothing to measure.
    EXPECT_EQ(boundaryContrast(disc(64, 12, 0.2f, 0.8f), Image(64, 64, 1, 0)).outlinePixels, 0);
}

TEST(BoundaryContrastTest, MichelsonContrastOfADarkCavity)
{
    const Image footprint = disc(64, 12, 1, 0);
    // The same disc, dark inside: 2 pixels in and out of the outline lie on either side.
    const BoundaryContrast c = boundaryContrast(disc(64, 12, 0.2f, 0.8f), footprint);
    EXPECT_NEAR(c.contrast, 0.6 / 1.02, 0.03);
    EXPECT_NEAR(c.step, 0.6, 0.05);
    // Half as bright: the same contrast but for ε.
    const BoundaryContrast half = boundaryContrast(disc(64, 12, 0.1f, 0.4f), footprint);
    EXPECT_NEAR(half.contrast, c.contrast, 0.03);
    EXPECT_NEAR(half.step, c.step / 2, 0.03);
    // A disc of the wrong place scores lower than the right one.
    const Image shifted = disc(64, 12, 1, 0);
    Image elsewhere(64, 64, 1, 0.8f);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            if (std::hypot(x - 12.0, y - 12.0) <= 6) elsewhere.at(x, y, 0) = 0.2f;
    EXPECT_LT(boundaryContrast(elsewhere, shifted).contrast, 0.05);
    EXPECT_THROW(boundaryContrast(Image(8, 8, 1), Image(9, 8, 1)), ValueError);
}

TEST(SecondDifferenceTest, SmoothMotionIsZeroABlipIsNot)
{
    // A linear ramp in time: every interior second difference is 0; an open sequence's ends are NaN.
    std::vector<Image> ramp;
    for (int t = 0; t < 6; ++t) ramp.push_back(Image(4, 3, 3, 0.1f * float(t) + 0.05f));
    const auto open = secondDifferences(ramp, false);
    ASSERT_EQ(open.size(), 6u);
    EXPECT_TRUE(std::isnan(open.front()));
    EXPECT_TRUE(std::isnan(open.back()));
    for (size_t t = 1; t + 1 < open.size(); ++t) EXPECT_NEAR(open[t], 0.0, 1e-6);
    // One frame of 0.5 among frames of 0, closed: 2 · 0.5 there, 0.5 beside it (wrapping), 0 elsewhere.
    std::vector<Image> blip(5, Image(4, 4, 1, 0.0f));
    blip[0] = Image(4, 4, 1, 0.5f);
    const auto closed = secondDifferences(blip, true);
    EXPECT_NEAR(closed[0], 1.0, 1e-12);
    EXPECT_NEAR(closed[1], 0.5, 1e-12);
    EXPECT_NEAR(closed[4], 0.5, 1e-12);
    EXPECT_NEAR(closed[2], 0.0, 1e-12);
    EXPECT_TRUE(std::isnan(secondDifferences({blip[0], blip[1]}, true)[0]));
    EXPECT_THROW(secondDifferences({Image(2, 2, 1), Image(2, 3, 1), Image(2, 2, 1)}, true), ValueError);
}

TEST(SecondDifferenceTest, MatchesAFloat64ReferenceOnRandomFrames)
{
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0, 1);
    std::vector<Image> frames(7, Image(5, 4, 3));
    for (auto& f : frames)
        for (auto& p : f.pixels) p = u(rng);
    const auto got = secondDifferences(frames, true);
    for (size_t t = 0; t < frames.size(); ++t) {
        const auto& a = frames[(t + 6) % 7].pixels;
        const auto& b = frames[t].pixels;
        const auto& c = frames[(t + 1) % 7].pixels;
        double sum = 0;
        for (size_t i = 0; i < b.size(); ++i) sum += std::abs(double(c[i]) - 2.0 * double(b[i]) + double(a[i]));
        EXPECT_NEAR(got[t], sum / double(b.size()), 1e-12);
    }
}

TEST(SequencePositionTest, NumbersOnly)
{
    EXPECT_EQ(sequencePosition("355", "a"), 355.0);
    EXPECT_EQ(sequencePosition("-2.5", "a"), -2.5);
    EXPECT_THROW(sequencePosition("x", "a"), ValueError);
    EXPECT_THROW(sequencePosition("5deg", "a"), ValueError);
    EXPECT_THROW(sequencePosition("", "a"), ValueError);
}

}  // namespace
}  // namespace ibatm
