// Tests of the image metrics (core/image_metrics.h, core/ssim.h, core/flip.h).
//
// PSNR, SSIM, MSE and max error are checked against scikit-image/numpy values that
// tests/reference/make_metric_fixtures.py wrote into tests/data/metrics/expected.json.
// MS-SSIM and FLIP have no external reference offline: they are checked against the
// script's own numpy implementations (flip_numpy uses direct 2D filters, so it checks
// the separable ones here), against hand-computed values, and for identity, symmetry,
// monotonicity in noise and thread-count independence.
#include "core/image_metrics.h"
#include "core/errors.h"
#include "core/flip.h"
#include "core/image_io.h"
#include "core/ssim.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>

using namespace ibatm;

namespace {

constexpr double kSkimageTolerance = 1e-6;  // SSIM, PSNR vs scikit-image (brief)
constexpr double kExactTolerance = 1e-12;   // MSE, max error: the same float64 sums
constexpr double kNumpyTolerance = 1e-7;    // MS-SSIM, FLIP vs the script's numpy
constexpr double kColourTolerance = 1e-6;
constexpr double kTextbookTolerance = 2e-2;  // CIELAB values printed to 4 decimals

const std::string kDataDir = std::string(IBATM_SOURCE_DIR) + "/tests/data/metrics/";

Image noisy(const Image& base, double sigma, unsigned seed)
{
    std::mt19937 rng(seed);
    std::normal_distribution<float> unit(0.0f, 1.0f);
    Image out = base;
    for (float& v : out.pixels)
        v = std::clamp(v + static_cast<float>(sigma) * unit(rng), 0.0f, 1.0f);
    return out;
}

/// A smooth image with a hard-edged square, in [0.1, 0.9].
Image pattern(int w, int h)
{
    Image img(w, h, 3);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            for (int c = 0; c < 3; ++c) {
                float v =
                    0.5f + 0.3f * std::sin(0.17f * x * (c + 1)) * std::cos(0.11f * y);
                if (x > w / 3 && x < w / 2 && y > h / 4 && y < h / 2) v = 0.9f - 0.2f * c;
                img.at(x, y, c) = v;
            }
        }
    }
    return img;
}

}  // namespace

TEST(ImageMetrics, FixturesMatchScikitImage)
{
    const YAML::Node expected = YAML::LoadFile(kDataDir + "expected.json");
    const YAML::Node cases = expected["cases"];
    ASSERT_GE(cases.size(), 8u);
    for (const YAML::Node& c : cases) {
        const std::string name = c["name"].as<std::string>();
        SCOPED_TRACE(name);
        const Image ref = readImage(kDataDir + c["reference"].as<std::string>());
        const Image test = readImage(kDataDir + c["test"].as<std::string>());
        const ImageMetrics m = computeImageMetrics(ref, test);
        EXPECT_NEAR(m.peak, c["peak"].as<double>(), kExactTolerance);
        EXPECT_NEAR(m.mse, c["mse"].as<double>(), kExactTolerance);
        EXPECT_NEAR(m.rmse, std::sqrt(c["mse"].as<double>()), kExactTolerance);
        EXPECT_NEAR(m.maxAbsError, c["max_abs_error"].as<double>(), kExactTolerance);
        if (c["psnr"].IsNull()) {
            EXPECT_TRUE(std::isinf(m.psnr) && m.psnr > 0.0);
        } else {
            EXPECT_NEAR(m.psnr, c["psnr"].as<double>(), kSkimageTolerance);
        }
        EXPECT_NEAR(m.ssim, c["ssim"].as<double>(), kSkimageTolerance);
        EXPECT_NEAR(m.flip, c["flip_numpy"].as<double>(), kNumpyTolerance);
        if (c["ms_ssim_numpy"]) {
            ASSERT_TRUE(m.msSsim.has_value());
            EXPECT_NEAR(*m.msSsim, c["ms_ssim_numpy"].as<double>(), kNumpyTolerance);
        } else {
            EXPECT_FALSE(m.msSsim.has_value());
        }
    }
}

TEST(ImageMetrics, HandComputedErrors)
{
    Image a(2, 1, 1), b(2, 1, 1);
    a.pixels = {0.0f, 1.0f};
    b.pixels = {0.5f, 1.0f};
    // Grey is replicated, so the mean over 6 samples is (3 * 0.25) / 6 = 0.125.
    EXPECT_DOUBLE_EQ(mse(a, b), 0.125);
    EXPECT_DOUBLE_EQ(maxAbsError(a, b), 0.5);
    EXPECT_NEAR(psnr(a, b, 1.0), 10.0 * std::log10(8.0), 1e-12);
    EXPECT_NEAR(psnr(a, b, 2.0), 10.0 * std::log10(32.0), 1e-12);
    EXPECT_TRUE(std::isinf(psnr(a, a, 1.0)));
    EXPECT_THROW(psnr(a, b, 0.0), ValueError);
}

TEST(ImageMetrics, DefaultPeakIsOneForDisplayImagesAndTheMaximumForHdr)
{
    Image img(2, 1, 3, 0.5f);
    EXPECT_EQ(defaultPeak(img), 1.0);
    img.at(1, 0, 2) = 3.5f;
    EXPECT_EQ(defaultPeak(img), 3.5);
    Image rgba(1, 1, 4, 0.5f);
    rgba.pixels[3] = 9.0f;  // alpha does not count
    EXPECT_EQ(defaultPeak(rgba), 1.0);
}

TEST(ImageMetrics, AlphaIsIgnoredAndGreyReplicated)
{
    const Image rgb = pattern(24, 20);
    const Image other = noisy(rgb, 0.05, 3);
    Image rgba(24, 20, 4), otherRgba(24, 20, 4);
    for (int y = 0; y < 20; ++y) {
        for (int x = 0; x < 24; ++x) {
            for (int c = 0; c < 3; ++c) {
                rgba.at(x, y, c) = rgb.at(x, y, c);
                otherRgba.at(x, y, c) = other.at(x, y, c);
            }
            rgba.at(x, y, 3) = 0.0f;
            otherRgba.at(x, y, 3) = 1.0f;
        }
    }
    EXPECT_EQ(ssim(rgba, otherRgba), ssim(rgb, other));
    EXPECT_EQ(mse(rgba, otherRgba), mse(rgb, other));
    EXPECT_EQ(flip(rgba, otherRgba).mean, flip(rgb, other).mean);
}

TEST(ImageMetrics, RejectsMismatchedSmallOrNonFiniteImages)
{
    EXPECT_THROW(mse(Image(4, 4, 3), Image(4, 5, 3)), ValueError);
    EXPECT_THROW(ssim(Image(10, 40, 3), Image(10, 40, 3)), ValueError);
    EXPECT_THROW(msSsim(Image(160, 200, 3), Image(160, 200, 3)), ValueError);
    EXPECT_THROW(flip(Image(4, 4, 3), Image(5, 4, 3)), ValueError);
    Image bad(12, 12, 3, 0.5f);
    bad.pixels[7] = std::nanf("");
    EXPECT_THROW(computeImageMetrics(bad, Image(12, 12, 3, 0.5f)), ValueError);
    // Below MS-SSIM's size the set is still computed, without MS-SSIM.
    EXPECT_FALSE(
        computeImageMetrics(Image(12, 12, 3), Image(12, 12, 3)).msSsim.has_value());
}

TEST(ImageMetrics, IdentityAndSymmetry)
{
    const Image a = pattern(170, 165);
    const Image b = noisy(a, 0.04, 5);
    EXPECT_EQ(ssim(a, a), 1.0);
    EXPECT_NEAR(msSsim(a, a), 1.0, 1e-15);
    const FlipResult same = flip(a, a);
    EXPECT_EQ(same.mean, 0.0);
    EXPECT_EQ(ssim(a, b), ssim(b, a));
    EXPECT_EQ(msSsim(a, b), msSsim(b, a));
    EXPECT_EQ(flip(a, b).mean, flip(b, a).mean);
}

TEST(ImageMetrics, WorseWithMoreNoise)
{
    const Image a = pattern(170, 165);
    double lastSsim = 1.0, lastMs = 1.0, lastFlip = 0.0;
    for (double sigma : {0.01, 0.03, 0.1, 0.3}) {
        SCOPED_TRACE(sigma);
        const Image b = noisy(a, sigma, 9);  // the same unit noise, scaled
        const double s = ssim(a, b), ms = msSsim(a, b), f = flip(a, b).mean;
        EXPECT_LT(s, lastSsim);
        EXPECT_LT(ms, lastMs);
        EXPECT_GT(f, lastFlip);
        EXPECT_GE(f, 0.0);
        EXPECT_LE(f, 1.0);
        lastSsim = s;
        lastMs = ms;
        lastFlip = f;
    }
}

TEST(ImageMetrics, ResultsDoNotDependOnThreadCount)
{
    const Image a = pattern(180, 170);
    const Image b = noisy(a, 0.05, 13);
    const ImageMetrics many = computeImageMetrics(a, b);
    ImageMetrics one;
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
        one = computeImageMetrics(a, b);
    }
    EXPECT_EQ(one.mse, many.mse);
    EXPECT_EQ(one.maxAbsError, many.maxAbsError);
    EXPECT_EQ(one.ssim, many.ssim);
    EXPECT_EQ(one.msSsim, many.msSsim);
    EXPECT_EQ(one.flip, many.flip);
    EXPECT_EQ(one.flipErrorMap.pixels, many.flipErrorMap.pixels);
}

TEST(Flip, ColourTransformsMatchHandValues)
{
    // sRGB EOTF: 0.5 -> ((0.5 + 0.055) / 1.055)^2.4; the linear segment below 0.04045.
    EXPECT_NEAR(srgbToLinear(0.5), 0.21404114048223255, 1e-15);
    EXPECT_DOUBLE_EQ(srgbToLinear(0.04), 0.04 / 12.92);
    EXPECT_DOUBLE_EQ(srgbToLinear(1.0), 1.0);
    // White is (100, 0, 0) in YCxCz and L*a*b*, black (-16, 0, 0) in YCxCz.
    const Color3 white = linearRgbToYCxCz({1.0, 1.0, 1.0});
    EXPECT_NEAR(white[0], 100.0, kColourTolerance);
    // Cx, Cz of white are only as small as the rounding of FLIP's white constants.
    EXPECT_NEAR(white[1], 0.0, 1e-4);
    EXPECT_NEAR(white[2], 0.0, 1e-4);
    EXPECT_NEAR(linearRgbToYCxCz({0.0, 0.0, 0.0})[0], -16.0, kColourTolerance);
    const Color3 whiteLab = linearRgbToHuntLab({1.0, 1.0, 1.0});
    EXPECT_NEAR(whiteLab[0], 100.0, kColourTolerance);
    // Textbook CIELAB of the sRGB primaries (D65): green (87.7347, -86.1827, 83.1793),
    // blue (32.3026, 79.1967, -107.8637); Hunt scales a, b by L / 100.
    // FLIP's rational sRGB matrix and rounded white differ from the textbook's in the
    // 4th-5th digit, hence the loose tolerance (it still catches a wrong step).
    const Color3 green = linearRgbToHuntLab({0.0, 1.0, 0.0});
    EXPECT_NEAR(green[0], 87.7347, kTextbookTolerance);
    EXPECT_NEAR(green[1] / (0.01 * green[0]), -86.1827, kTextbookTolerance);
    EXPECT_NEAR(green[2] / (0.01 * green[0]), 83.1793, kTextbookTolerance);
    const Color3 blue = linearRgbToHuntLab({0.0, 0.0, 1.0});
    EXPECT_NEAR(blue[0], 32.3026, kTextbookTolerance);
    EXPECT_NEAR(blue[1] / (0.01 * blue[0]), 79.1967, kTextbookTolerance);
    EXPECT_NEAR(blue[2] / (0.01 * blue[0]), -107.8637, kTextbookTolerance);
    // HyAB(green, blue) from the textbook values: 55.4321 + hypot(101.1950, 107.8199).
    EXPECT_NEAR(flipMaxHyab(), 55.4321 + std::hypot(101.1944, 107.8197),
                4.0 * kTextbookTolerance);
    // YCxCz -> linear RGB inverts the forward transform (its matrix has 9 digits).
    const Color3 rgb = {0.2, 0.7, 0.4};
    const Color3 back = yCxCzToLinearRgb(linearRgbToYCxCz(rgb));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], rgb[k], 1e-7);
}

TEST(Flip, ConstantImagesReduceToTheColourTerm)
{
    // No features in constant images, so each pixel is the redistributed HyAB error:
    // black vs white differ in L by 100 (a, b by the rounding of the white constants).
    const FlipResult r = flip(Image(16, 12, 3, 0.0f), Image(16, 12, 3, 1.0f));
    const double cmax = std::pow(flipMaxHyab(), 0.7);
    const Color3 white = linearRgbToHuntLab({1.0, 1.0, 1.0});
    const Color3 black = linearRgbToHuntLab({0.0, 0.0, 0.0});
    const double hyab = std::abs(white[0] - black[0]) +
                        std::hypot(white[1] - black[1], white[2] - black[2]);
    EXPECT_NEAR(hyab, 100.0, 1e-4);
    const double dc = std::pow(hyab, 0.7);
    const double expected = dc < 0.4 * cmax
                                ? 0.95 / (0.4 * cmax) * dc
                                : 0.95 + (dc - 0.4 * cmax) / (0.6 * cmax) * 0.05;
    // The filtered colour returns to RGB through the 9-digit inverse matrix first.
    EXPECT_NEAR(r.mean, expected, 1e-8);
    for (float v : r.errorMap.pixels) EXPECT_NEAR(v, expected, 1e-6);
    EXPECT_EQ(r.errorMap.channels, 1);
    EXPECT_THROW(flip(Image(4, 4, 3), Image(4, 4, 3), 0.0), ValueError);
}

TEST(Flip, DefaultPixelsPerDegree)
{
    // 0.7 m wide, 3840 pixels, seen from 0.7 m (the reference implementation's default).
    EXPECT_NEAR(kFlipDefaultPixelsPerDegree, 67.0206432, 1e-6);
}

TEST(Flip, OnePreparedReferenceServesManyTests)
{
    // A sweep compares every render with one reference: its half of FLIP is computed
    // once, and each comparison is the one-call FLIP's, bit for bit.
    const Image ref = pattern(40, 30);
    const FlipReference prepared = prepareFlip(ref);
    for (unsigned seed = 1; seed <= 4; ++seed) {
        const Image test = noisy(ref, 0.05 * seed, seed);
        const FlipResult once = flip(ref, test), reused = flip(prepared, test);
        EXPECT_EQ(once.mean, reused.mean);
        EXPECT_EQ(once.errorMap.pixels, reused.errorMap.pixels);
    }
    EXPECT_THROW(flip(prepared, Image(41, 30, 3)), ValueError);
    EXPECT_THROW(prepareFlip(ref, -1.0), ValueError);
}

namespace {

/// Random values in [0, 1]; grey: every pixel's channels equal.
Image randomImage(int w, int h, unsigned seed, bool grey)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    Image img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float g = unit(rng);
            for (int c = 0; c < 3; ++c) img.at(x, y, c) = grey ? g : unit(rng);
        }
    return img;
}

/// scipy.ndimage's index maps, written out independently of core/image_filter.cpp.
int reflectIndex(int i, int n)
{
    while (i < 0 || i >= n) i = i < 0 ? -i - 1 : 2 * n - i - 1;
    return i;
}

/// Mean SSIM over RGB with direct 2D window sums over the cropped region, where every
/// window lies inside the image (float64, the textbook formula).
double directSsim(const Image& a, const Image& b)
{
    const std::vector<double> k = gaussianKernel(1.5, 5);
    const double c1 = 1e-4, c2 = 9e-4;
    double total = 0.0;
    for (int c = 0; c < 3; ++c) {
        double sum = 0.0;
        for (int y = 5; y < a.height - 5; ++y)
            for (int x = 5; x < a.width - 5; ++x) {
                double mx = 0, my = 0, mxx = 0, myy = 0, mxy = 0;
                for (int j = -5; j <= 5; ++j)
                    for (int i = -5; i <= 5; ++i) {
                        const double w = k[size_t(i + 5)] * k[size_t(j + 5)];
                        const double u = a.at(x + i, y + j, c), v = b.at(x + i, y + j, c);
                        mx += w * u, my += w * v, mxx += w * u * u, myy += w * v * v, mxy += w * u * v;
                    }
                const double vx = mxx - mx * mx, vy = myy - my * my, vxy = mxy - mx * my;
                sum += (2 * mx * my + c1) * (2 * vxy + c2) / ((mx * mx + my * my + c1) * (vx + vy + c2));
            }
        total += sum / (double(a.width - 10) * (a.height - 10));
    }
    return total / 3;
}

}  // namespace

TEST(ImageFilter, CorrelateSeparableMatchesDirectSumsOnRandomPlanes)
{
    // The vectorised passes against a direct float64 double loop, for both borders,
    // kernels wider than the plane (reflect over several periods) and odd sizes.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (const auto& [w, h, r] : {std::array{37, 23, 5}, std::array{3, 7, 6}, std::array{128, 5, 10},
                                  std::array{1, 1, 2}}) {
        Plane in(w, h);
        for (double& v : in.values) v = unit(rng);
        std::vector<double> kx(size_t(2 * r + 1)), ky(kx.size());
        for (double& v : kx) v = unit(rng);
        for (double& v : ky) v = unit(rng);
        for (const Border border : {Border::Reflect, Border::Replicate}) {
            const auto index = [&](int i, int n) {
                return border == Border::Reflect ? reflectIndex(i, n) : std::clamp(i, 0, n - 1);
            };
            const Plane out = correlateSeparable(in, kx, ky, border);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    double want = 0.0;
                    for (int j = -r; j <= r; ++j)
                        for (int i = -r; i <= r; ++i)
                            want += kx[size_t(i + r)] * ky[size_t(j + r)] * in.at(index(x + i, w), index(y + j, h));
                    EXPECT_NEAR(out.at(x, y), want, 1e-12) << w << "x" << h << " r " << r << " at " << x << "," << y;
                }
        }
    }
}

TEST(Ssim, PreparedReferenceMatchesDirectSsimOnRandomImages)
{
    // One reference's half computed once serves many tests, bit for bit the one-call
    // SSIM, and both within 1e-12 of the direct 2D window sums; grey images (whose
    // channels are computed once) and colour ones, on either side.
    for (const bool greyRef : {true, false}) {
        const Image ref = randomImage(29, 21, greyRef ? 1 : 2, greyRef);
        const SsimReference prepared = prepareSsim(ref);
        for (unsigned seed = 3; seed <= 6; ++seed) {
            const bool greyTest = seed % 2 == 1;
            // Half noise, half the reference: SSIM well away from 0 and 1.
            Image test = randomImage(29, 21, seed, greyTest);
            for (size_t i = 0; i < test.pixels.size(); ++i)
                test.pixels[i] = 0.5f * (test.pixels[i] + ref.pixels[greyTest ? i - i % 3 : i]);
            const double reused = ssim(prepared, test);
            EXPECT_EQ(reused, ssim(ref, test));
            EXPECT_NEAR(reused, directSsim(ref, test), 1e-12) << greyRef << greyTest;
        }
        EXPECT_EQ(ssim(prepared, ref), 1.0);
    }
    EXPECT_THROW(ssim(prepareSsim(randomImage(29, 21, 1, true)), Image(30, 21, 3)), ValueError);
    EXPECT_THROW(prepareSsim(Image(10, 40, 3)), ValueError);
}
