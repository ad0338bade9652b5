// Tests for G's float screen (core/gradient_max.cpp): gradientMax() must give the bits of
// the double gradient of every voxel (gradientMaxOfEveryVoxel) on every voxel type, shape
// (one-voxel axes included), spacing and window (clamping ones too), with non-finite
// voxels, near-ties and lone spikes, on one thread and two; and the screen must actually
// run where its bound holds.
#include "core/generators.h"
#include "core/volume.h"
#include "core/voxel_passes.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>

namespace ibatm {
namespace {

template <class T>
constexpr VoxelType typeOf()
{
    return std::is_same_v<T, uint8_t>    ? VoxelType::UInt8
           : std::is_same_v<T, uint16_t> ? VoxelType::UInt16
           : std::is_same_v<T, int16_t>  ? VoxelType::Int16
           : std::is_same_v<T, float>    ? VoxelType::Float32
                                         : VoxelType::Float64;
}

/// A grid of f(i, j, k) in [0, 1] mapped onto T's range (floats: onto [-700, 1300]).
template <class T>
RawGrid gridOf(const std::array<int64_t, 3>& dims, const std::array<double, 3>& spacing,
               const std::function<double(int64_t, int64_t, int64_t)>& f)
{
    RawGrid g;
    g.dims = dims;
    g.spacing = spacing;
    g.type = typeOf<T>();
    g.data.resize(g.voxelCount() * sizeof(T));
    size_t at = 0;
    for (int64_t k = 0; k < dims[2]; ++k)
        for (int64_t j = 0; j < dims[1]; ++j)
            for (int64_t i = 0; i < dims[0]; ++i, ++at) {
                const double u = f(i, j, k);
                T v;
                if constexpr (std::is_integral_v<T>) {
                    const double lo = std::numeric_limits<T>::lowest(), hi = std::numeric_limits<T>::max();
                    v = T(std::clamp(std::round(lo + u * (hi - lo)), lo, hi));
                } else {
                    v = std::isfinite(u) ? T(u * 2000.0 - 700.0) : T(u);
                }
                std::memcpy(g.data.data() + at * sizeof(T), &v, sizeof(T));
            }
    return g;
}

/// Checks gradientMax() against the full pass on the data range and on windows inside
/// it; returns how many of the windows the screen answered.
int checkWindows(const RawGrid& g)
{
    const ValueRange r = scanValueRange(g);
    const double span = r.max - r.min;
    const std::pair<double, double> windows[] = {
        {r.min, r.max},
        {double(float(r.min + 0.3 * span)), double(float(r.max - 0.2 * span))},  // clamps, float holds it
        {r.min + 0.1 * span + 0.01, r.max},                                      // float may not hold it
        {r.min - 7.0 * span, r.max + 3.0 * span}};                               // wider than the data
    int screened = 0;
    for (const auto& [lo, hi] : windows)
        for (int threads : {1, 2}) {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
            const double full = gradientMaxOfEveryVoxel(g, lo, hi);
            EXPECT_EQ(gradientMax(g, lo, hi), full) << "window " << lo << " " << hi << ", " << threads << " threads";
            if (const auto s = screenedGradientMax(g, lo, hi)) {
                EXPECT_EQ(*s, full) << "window " << lo << " " << hi;
                screened += threads == 1;
            }
        }
    return screened;
}

const std::array<int64_t, 3> kShapes[] = {{37, 29, 23}, {1, 31, 17}, {26, 1, 19}, {33, 21, 1}, {1, 1, 40},
                                          {40, 1, 1},   {2, 3, 4},   {1, 1, 1},   {64, 8, 9}};
const std::array<double, 3> kSpacings[] = {{1, 1, 1}, {0.5, 0.7, 2.0}, {1.3, 1.0, 0.25}};

/// Smooth fields with noise of `noise` (relative), non-finite voxels in floats where `holes`.
template <class T>
void checkSmooth(uint32_t seed, double noise, bool holes, int& screened, int& windows)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double a = 0.05 + 0.3 * u(rng), b = 0.05 + 0.3 * u(rng), c = 0.05 + 0.3 * u(rng), p = 6.0 * u(rng);
    for (const auto& dims : kShapes)
        for (const auto& spacing : kSpacings) {
            SCOPED_TRACE("seed " + std::to_string(seed) + ", dims " + std::to_string(dims[0]) + "x" +
                         std::to_string(dims[1]) + "x" + std::to_string(dims[2]) + ", spacing " +
                         std::to_string(spacing[0]) + " " + std::to_string(spacing[1]) + " " +
                         std::to_string(spacing[2]));
            const RawGrid g = gridOf<T>(dims, spacing, [&](int64_t i, int64_t j, int64_t k) {
                const double r = u(rng);
                if (holes && r < 0.01)
                    return r < 0.003   ? std::numeric_limits<double>::quiet_NaN()
                           : r < 0.006 ? std::numeric_limits<double>::infinity()
                                       : -std::numeric_limits<double>::infinity();
                const double s = 0.5 + 0.4 * std::sin(a * double(i) + p) * std::cos(b * double(j)) *
                                           std::sin(c * double(k) + 1.0);
                return s + noise * (u(rng) - 0.5);
            });
            screened += checkWindows(g);
            windows += 4;
        }
}

TEST(GradientMax, TheScreenGivesTheFullPassBitsOnSmoothAndNoisyFields)
{
    int screened = 0, windows = 0;
    for (uint32_t seed = 1; seed <= 3; ++seed) {
        checkSmooth<uint8_t>(seed, 0.02, false, screened, windows);
        checkSmooth<uint16_t>(seed + 10, 1e-3, false, screened, windows);
        checkSmooth<int16_t>(seed + 20, 0.0, false, screened, windows);
        checkSmooth<float>(seed + 30, 1e-6, seed % 2 == 1, screened, windows);
        checkSmooth<double>(seed + 40, 1e-6, seed % 2 == 1, screened, windows);
    }
    // The screen answers most of them (it leaves float64, windows float cannot hold,
    // single voxels and fields with too many near-ties to the full pass).
    EXPECT_GT(screened, windows / 4) << screened << " of " << windows;
}

TEST(GradientMax, UniformNoiseAndExactTiesGiveTheFullPassBits)
{
    // Many rows within the slack of the best (or all rows equal): many candidates.
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const auto& dims : kShapes)
        for (const auto& spacing : kSpacings) {
            checkWindows(gridOf<uint8_t>(dims, spacing, [&](int64_t, int64_t, int64_t) { return u(rng); }));
            checkWindows(gridOf<float>(dims, spacing, [&](int64_t, int64_t, int64_t) { return u(rng); }));
            checkWindows(gridOf<uint16_t>(dims, spacing, [&](int64_t i, int64_t j, int64_t k) {
                return double(3 * i + 5 * j + 7 * k) / 600.0;
            }));
            checkWindows(gridOf<float>(dims, spacing, [&](int64_t i, int64_t j, int64_t k) {
                return 0.5 + 1e-3 * double(i + j + k);  // a ramp: every row ties up to rounding
            }));
        }
}

TEST(GradientMax, ALoneSpikeAtAFaceEdgeOrCornerIsFound)
{
    const std::array<int64_t, 3> dims{23, 17, 13};
    const int64_t spots[][3] = {{0, 0, 0}, {22, 16, 12}, {0, 8, 6}, {22, 0, 6}, {11, 16, 0}, {11, 8, 12}, {11, 8, 6}};
    for (const auto& at : spots)
        for (double height : {1.0, 0.501, 1e-4}) {
            SCOPED_TRACE(std::to_string(at[0]) + " " + std::to_string(at[1]) + " " + std::to_string(at[2]) +
                         ", height " + std::to_string(height));
            auto spike = [&](int64_t i, int64_t j, int64_t k) {
                // A gentle slope everywhere, and one voxel above it.
                const double s = 0.5 + 1e-5 * double(i + 2 * j + 3 * k);
                return i == at[0] && j == at[1] && k == at[2] ? s + height * 0.49 : s;
            };
            for (const auto& spacing : kSpacings) {
                checkWindows(gridOf<float>(dims, spacing, spike));
                checkWindows(gridOf<uint16_t>(dims, spacing, spike));
                checkWindows(gridOf<int16_t>(dims, spacing, spike));
            }
        }
}

TEST(GradientMax, ARowThatFloatRanksBelowAnotherIsStillFound)
{
    // Two corners of a 1 × 8 × 8 grid with one-sided gradients (p, q) and (p', q'), nearly
    // tied in |∇|², that float arithmetic (the screen's, on unit spacing: the weights are
    // 1) ranks one way and exact arithmetic the other: the double maximum is in the row
    // the screen ranks second. (This file is built without FMA contraction, as the screen.)
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(1.0f, 2.0f);
    int reversed = 0;
    for (int trial = 0; trial < 4000 && reversed < 40; ++trial) {
        const float p = u(rng), q = u(rng), p2 = u(rng);
        const double rest = double(p) * p + double(q) * q - double(p2) * p2;
        if (rest < 1.0) continue;
        float q2 = std::nextafter(float(std::sqrt(rest)), 0.0f);
        for (int step = 0; step < 3; ++step, q2 = std::nextafter(q2, 4.0f)) {
            const float pp = p * p, qq = q * q, pp2 = p2 * p2, qq2 = q2 * q2;
            const float estA = pp + qq, estB = pp2 + qq2;
            const double exactA = double(p) * p + double(q) * q, exactB = double(p2) * p2 + double(q2) * q2;
            if (!((estA > estB && exactB > exactA * (1 + 1e-12)) || (estB > estA && exactA > exactB * (1 + 1e-12))))
                continue;
            ++reversed;
            RawGrid g;
            g.dims = {1, 8, 8};
            g.type = VoxelType::Float32;
            std::vector<float> v(64, 0.0f);
            v[1 + 8 * 0] = p;     // corner (j, k) = (0, 0): ∇ = (p, q)
            v[0 + 8 * 1] = q;
            v[6 + 8 * 7] = -p2;   // corner (7, 7): ∇ = (p', q')
            v[7 + 8 * 6] = -q2;
            g.data.resize(v.size() * sizeof(float));
            std::memcpy(g.data.data(), v.data(), g.data.size());
            const ValueRange r = scanValueRange(g);
            const auto screened = screenedGradientMax(g, r.min, r.max);
            ASSERT_TRUE(screened.has_value());
            EXPECT_EQ(*screened, gradientMaxOfEveryVoxel(g, r.min, r.max)) << p << " " << q << " " << p2 << " " << q2;
        }
    }
    EXPECT_GE(reversed, 20);
}

TEST(GradientMax, TheScreenRunsOnTheMarschnerLobbVolume)
{
    const RawGrid g = makeMarschnerLobb({41, 41, 41});
    const ValueRange r = scanValueRange(g);
    const auto s = screenedGradientMax(g, r.min, r.max);
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(*s, gradientMaxOfEveryVoxel(g, r.min, r.max));
    checkWindows(g);
}

TEST(GradientMax, ExtremeValuesFallBackToTheFullPass)
{
    // Differences that overflow float, or too small for float's range: the full pass.
    for (const double scale : {1e38, 1e-30}) {
        RawGrid g = gridOf<float>({9, 7, 5}, {1, 1, 1}, [](int64_t i, int64_t j, int64_t k) {
            return double((i * 7 + j * 3 + k) % 5) / 4.0;
        });
        float* v = reinterpret_cast<float*>(g.data.data());
        for (size_t i = 0; i < g.voxelCount(); ++i) v[i] = float((double(v[i]) + 700.0) / 2000.0 * scale - scale / 2);
        const ValueRange r = scanValueRange(g);
        EXPECT_FALSE(screenedGradientMax(g, r.min, r.max).has_value()) << scale;
        EXPECT_EQ(gradientMax(g, r.min, r.max), gradientMaxOfEveryVoxel(g, r.min, r.max)) << scale;
    }
}

}  // namespace
}  // namespace ibatm
