// Tests for the streaming voxel passes (core/voxel_passes.h): each is held bit for bit to
// the plain per-voxel formula of SPEC §1–2 written out here, on random grids of every
// voxel type, shape (single-voxel axes included), spacing and window, with non-finite
// voxels, and for one thread and two.
#include "core/volume.h"
#include "core/voxel_passes.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

namespace ibatm {
namespace {

template <class T>
RawGrid randomGrid(std::mt19937& rng, const std::array<int64_t, 3>& dims, const std::array<double, 3>& spacing,
                   bool nonFinite)
{
    RawGrid g;
    g.dims = dims;
    g.spacing = spacing;
    g.type = std::is_same_v<T, uint8_t>    ? VoxelType::UInt8
             : std::is_same_v<T, uint16_t> ? VoxelType::UInt16
             : std::is_same_v<T, int16_t>  ? VoxelType::Int16
             : std::is_same_v<T, float>    ? VoxelType::Float32
                                           : VoxelType::Float64;
    const size_t n = g.voxelCount();
    g.data.resize(n * sizeof(T));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (size_t i = 0; i < n; ++i) {
        T v;
        if constexpr (std::is_integral_v<T>) {
            v = T(double(std::numeric_limits<T>::lowest()) +
                  u(rng) * (double(std::numeric_limits<T>::max()) - double(std::numeric_limits<T>::lowest())));
        } else {
            v = T(u(rng) * 2000.0 - 700.0);
            const double r = u(rng);
            if (nonFinite && r < 0.03)
                v = r < 0.01 ? std::numeric_limits<T>::quiet_NaN()
                             : (r < 0.02 ? std::numeric_limits<T>::infinity() : -std::numeric_limits<T>::infinity());
        }
        std::memcpy(g.data.data() + i * sizeof(T), &v, sizeof(T));
    }
    return g;
}

// --- the plain formulas (SPEC §1–2), one voxel at a time -------------------------------

double plainS(const RawGrid& g, int64_t i, int64_t j, int64_t k, double lo, double hi)
{
    return normaliseValue(g.at(i, j, k), lo, hi);
}

std::array<double, 3> plainGradient(const RawGrid& g, int64_t i, int64_t j, int64_t k, double lo, double hi)
{
    const int64_t c[3] = {i, j, k};
    std::array<double, 3> out{};
    for (int a = 0; a < 3; ++a) {
        const int64_t len = g.dims[size_t(a)];
        const double h = g.spacing[size_t(a)];
        auto sAt = [&](int64_t o) {
            int64_t p[3] = {i, j, k};
            p[a] += o;
            return plainS(g, p[0], p[1], p[2], lo, hi);
        };
        if (len == 1) out[size_t(a)] = 0.0;
        else if (c[a] == 0) out[size_t(a)] = (sAt(1) - sAt(0)) / h;
        else if (c[a] == len - 1) out[size_t(a)] = (sAt(0) - sAt(-1)) / h;
        else out[size_t(a)] = (sAt(1) - sAt(-1)) / (2.0 * h);
    }
    return out;
}

template <class T>
void checkPasses(uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> side(1, 40);
    const std::array<int64_t, 3> dims{side(rng), side(rng) % 3 == 0 ? 1 : side(rng), side(rng)};
    const double spacings[] = {1.0, 0.5, 0.7, 2.0, 1.3};
    std::uniform_int_distribution<int> pick(0, 4);
    const std::array<double, 3> spacing{spacings[pick(rng)], spacings[pick(rng)], spacings[pick(rng)]};
    const RawGrid g = randomGrid<T>(rng, dims, spacing, seed % 2 == 0);
    SCOPED_TRACE("seed " + std::to_string(seed) + ", dims " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) +
                 "x" + std::to_string(dims[2]));

    // The range: finite voxels only.
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    size_t bad = 0;
    for (size_t v = 0; v < g.voxelCount(); ++v) {
        const double x = g.at(v);
        if (!std::isfinite(x)) {
            ++bad;
            continue;
        }
        lo = std::min(lo, x);
        hi = std::max(hi, x);
    }
    if (bad == g.voxelCount()) lo = hi = 0;

    for (int threads : {1, 2}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
        const ValueRange range = scanValueRange(g);
        EXPECT_EQ(range.min, lo);
        EXPECT_EQ(range.max, hi);
        EXPECT_EQ(range.nonFinite, bad);

        // A window inside the data range too, so that the clamps act.
        for (const auto& [wlo, whi] : {std::pair{lo, hi}, std::pair{lo + 0.3 * (hi - lo), hi - 0.2 * (hi - lo)}}) {
            std::vector<float> s(g.voxelCount());
            normaliseValues(g, wlo, whi, s.data());
            double max2 = 0;
            for (int64_t k = 0; k < dims[2]; ++k)
                for (int64_t j = 0; j < dims[1]; ++j)
                    for (int64_t i = 0; i < dims[0]; ++i) {
                        const size_t v = g.linearIndex(i, j, k);
                        ASSERT_EQ(s[v], float(plainS(g, i, j, k, wlo, whi))) << i << " " << j << " " << k;
                        const auto d = plainGradient(g, i, j, k, wlo, whi);
                        max2 = std::max(max2, std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
                    }
            const double gMax = gradientMax(g, wlo, whi);
            ASSERT_EQ(gMax, max2);

            const auto strides = packedStridesFor(dims);
            const size_t records = size_t(strides[2] * (dims[2] - 1) + strides[1] * (dims[1] - 1) + dims[0] + 1);
            std::vector<float> packed(4 * records, -7.0f);
            packValueGradients(g, wlo, whi, gMax, strides, packed.data());
            const double inv = gMax > 0 ? 1.0 / gMax : 0.0;
            for (int64_t k = 0; k < dims[2]; ++k)
                for (int64_t j = 0; j < dims[1]; ++j)
                    for (int64_t i = 0; i < dims[0]; ++i) {
                        const float* rec = &packed[size_t(4 * (i + j * strides[1] + k * strides[2]))];
                        const auto d = plainGradient(g, i, j, k, wlo, whi);
                        ASSERT_EQ(rec[0], float(plainS(g, i, j, k, wlo, whi)));
                        for (int c = 0; c < 3; ++c)
                            ASSERT_EQ(rec[1 + c], float(double(float(d[size_t(c)])) * inv)) << i << " " << j << " " << k;
                    }
        }
    }
}

TEST(VoxelPasses, MatchThePlainFormulasBitForBit)
{
    for (uint32_t seed = 1; seed <= 12; ++seed) {
        checkPasses<uint8_t>(seed);
        checkPasses<uint16_t>(seed + 100);
        checkPasses<int16_t>(seed + 200);
        checkPasses<float>(seed + 300);
        checkPasses<double>(seed + 400);
    }
}

/// How checkCellRanges() windows the values: the data's range, a window inside it (values
/// clamped at both ends), or an empty one (hi = lo).
enum class Window { Full, Clamping, Empty };

/// MacroGrid's fine cells the plain way: every voxel of each cell and its apron, s and
/// the magnitude of the packed layout's float components.
template <class T>
void checkCellRanges(uint32_t seed, bool gradients, Window window)
{
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> side(1, 45);
    const std::array<int64_t, 3> dims{side(rng), side(rng), side(rng)};
    const RawGrid g = randomGrid<T>(rng, dims, {1, 0.5, 1.5}, false);
    const ValueRange range = scanValueRange(g);
    const double span = range.max - range.min;
    const double wLo = window == Window::Full ? range.min : range.min + 0.3 * span;
    const double wHi = window == Window::Full ? range.max : window == Window::Empty ? wLo : range.min + 0.6 * span;
    const double gMax = gradientMax(g, wLo, wHi);
    const auto strides = packedStridesFor(dims);
    std::vector<float> packed(4 * size_t(strides[2] * (dims[2] - 1) + strides[1] * (dims[1] - 1) + dims[0] + 1));
    std::vector<CellRange> fromPack;
    packValueGradients(g, wLo, wHi, gMax, strides, packed.data(), &fromPack);
    const int cell = 8;
    const auto ranges = cellRanges(g, wLo, wHi, gradients ? std::optional<double>(gMax) : std::nullopt, cell);
    ASSERT_EQ(fromPack.size(), ranges.size());
    if (gradients)  // the packing pass gives the cells of the layout it writes
        for (size_t c = 0; c < ranges.size(); ++c) {
            ASSERT_EQ(fromPack[c].sMin, ranges[c].sMin);
            ASSERT_EQ(fromPack[c].sMax, ranges[c].sMax);
            ASSERT_EQ(fromPack[c].gMax, ranges[c].gMax);
        }
    int64_t n[3];
    for (int a = 0; a < 3; ++a) n[a] = std::max<int64_t>(1, (dims[size_t(a)] - 1 + cell - 1) / cell);
    ASSERT_EQ(ranges.size(), size_t(n[0] * n[1] * n[2]));
    for (int64_t cz = 0; cz < n[2]; ++cz)
        for (int64_t cy = 0; cy < n[1]; ++cy)
            for (int64_t cx = 0; cx < n[0]; ++cx) {
                const int64_t c[3] = {cx, cy, cz};
                int64_t lo[3], hi[3];
                for (int a = 0; a < 3; ++a) {
                    lo[a] = std::max<int64_t>(0, c[a] * cell - 1);
                    hi[a] = std::min<int64_t>(dims[size_t(a)] - 1, (c[a] + 1) * cell + 1);
                }
                float sMin = std::numeric_limits<float>::infinity(), sMax = -sMin, gm = 0;
                for (int64_t k = lo[2]; k <= hi[2]; ++k)
                    for (int64_t j = lo[1]; j <= hi[1]; ++j)
                        for (int64_t i = lo[0]; i <= hi[0]; ++i) {
                            const float* rec = &packed[size_t(4 * (i + j * strides[1] + k * strides[2]))];
                            sMin = std::min(sMin, rec[0]);
                            sMax = std::max(sMax, rec[0]);
                            gm = std::max(gm, gradients ? std::sqrt(rec[1] * rec[1] + rec[2] * rec[2] + rec[3] * rec[3])
                                                        : std::numeric_limits<float>::infinity());
                        }
                const CellRange& r = ranges[size_t(cx + n[0] * (cy + n[1] * cz))];
                ASSERT_EQ(r.sMin, sMin) << cx << " " << cy << " " << cz;
                ASSERT_EQ(r.sMax, sMax) << cx << " " << cy << " " << cz;
                ASSERT_EQ(r.gMax, gm) << cx << " " << cy << " " << cz;
            }
}

TEST(VoxelPasses, CellRangesAreThoseOfEveryVoxelOfTheCell)
{
    for (uint32_t seed = 1; seed <= 10; ++seed) {
        checkCellRanges<uint16_t>(seed, true, Window::Full);
        checkCellRanges<uint16_t>(seed + 50, false, Window::Full);
    }
}

// Without gradients, integer voxels take their own path (the cell's extremes are
// normalised, not every voxel): every type and window, against the same plain cells.
TEST(VoxelPasses, CellRangesWithoutGradientsForEveryTypeAndWindow)
{
    for (const Window w : {Window::Full, Window::Clamping, Window::Empty})
        for (uint32_t seed = 100; seed < 104; ++seed) {
            SCOPED_TRACE("window " + std::to_string(int(w)));
            checkCellRanges<uint8_t>(seed, false, w);
            checkCellRanges<uint16_t>(seed, false, w);
            checkCellRanges<int16_t>(seed, false, w);
            checkCellRanges<float>(seed, false, w);
            checkCellRanges<uint16_t>(seed, true, w);
        }
}

TEST(VoxelPasses, ALargeLayoutIsStreamedWithTheSameRecords)
{
    // 64 MiB of records and more are written with streaming stores.
    std::mt19937 rng(11);
    const std::array<int64_t, 3> dims{203, 160, 130};
    const RawGrid g = randomGrid<uint8_t>(rng, dims, {1, 1, 1}, false);
    const ValueRange range = scanValueRange(g);
    const double gMax = gradientMax(g, range.min, range.max);
    const auto strides = packedStridesFor(dims);
    std::vector<float> packed(4 * size_t(strides[2] * (dims[2] - 1) + strides[1] * (dims[1] - 1) + dims[0] + 1));
    ASSERT_GE(g.voxelCount() * 16, size_t(64) << 20);
    packValueGradients(g, range.min, range.max, gMax, strides, packed.data());
    std::uniform_int_distribution<int64_t> x(0, dims[0] - 1), y(0, dims[1] - 1), z(0, dims[2] - 1);
    for (int t = 0; t < 20000; ++t) {
        const int64_t i = t < 4 ? (t % 2) * (dims[0] - 1) : x(rng), j = y(rng), k = t < 4 ? (t / 2) * (dims[2] - 1) : z(rng);
        const float* rec = &packed[size_t(4 * (i + j * strides[1] + k * strides[2]))];
        const auto d = plainGradient(g, i, j, k, range.min, range.max);
        ASSERT_EQ(rec[0], float(plainS(g, i, j, k, range.min, range.max)));
        for (int c = 0; c < 3; ++c) ASSERT_EQ(rec[1 + c], float(double(float(d[size_t(c)])) * (1.0 / gMax)));
    }
}

TEST(VoxelPasses, EveryRecordBesideTheVoxelsIsWrittenZero)
{
    // The layout may be uninitialised memory: the pass itself zeroes the records between
    // rows and slabs and the one past the last voxel (the sampler reads them).
    std::mt19937 rng(17);
    for (const std::array<int64_t, 3> dims : {std::array<int64_t, 3>{70, 66, 3}, {1, 1, 1}, {65, 1, 2}, {17, 9, 5},
                                              {1, 70, 4}, {130, 129, 2}, {64, 64, 3}}) {
        SCOPED_TRACE(std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]));
        const RawGrid g = randomGrid<uint16_t>(rng, dims, {1, 1, 1}, false);
        const ValueRange range = scanValueRange(g);
        const double gMax = gradientMax(g, range.min, range.max);
        const auto strides = packedStridesFor(dims);
        const int64_t records = packedRecordCount(dims, strides);
        ASSERT_EQ(records, strides[2] * (dims[2] - 1) + strides[1] * (dims[1] - 1) + dims[0] + 1);
        std::vector<float> packed(4 * size_t(records), std::numeric_limits<float>::quiet_NaN());
        packValueGradients(g, range.min, range.max, gMax, strides, packed.data());
        std::vector<bool> voxel(size_t(records), false);
        for (int64_t k = 0; k < dims[2]; ++k)
            for (int64_t j = 0; j < dims[1]; ++j)
                for (int64_t i = 0; i < dims[0]; ++i) voxel[size_t(i + j * strides[1] + k * strides[2])] = true;
        for (size_t r = 0; r < size_t(records); ++r)
            for (int c = 0; c < 4; ++c) {
                const float v = packed[4 * r + size_t(c)];
                if (voxel[r])
                    ASSERT_FALSE(std::isnan(v)) << "voxel record " << r;
                else
                    ASSERT_EQ(v, 0.0f) << "record " << r << " of " << records;
            }
    }
}

TEST(VoxelPasses, AnEmptyWindowGivesZerosButPlusInfinityGivesOne)
{
    std::mt19937 rng(5);
    RawGrid g = randomGrid<float>(rng, {9, 4, 3}, {1, 1, 1}, true);
    std::vector<float> s(g.voxelCount(), 3.0f);
    normaliseValues(g, 2.0, 2.0, s.data());
    for (size_t v = 0; v < g.voxelCount(); ++v) EXPECT_EQ(s[v], float(normaliseValue(g.at(v), 2.0, 2.0)));
    // hi − lo overflows to +Inf: +Inf still reads as 1.
    const double big = std::numeric_limits<double>::max();
    normaliseValues(g, -big, big, s.data());
    for (size_t v = 0; v < g.voxelCount(); ++v) EXPECT_EQ(s[v], float(normaliseValue(g.at(v), -big, big)));
}

TEST(VoxelPasses, NothingFiniteGivesAnEmptyRange)
{
    RawGrid g;
    g.dims = {3, 1, 1};
    g.type = VoxelType::Float32;
    const float v[3] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                        -std::numeric_limits<float>::infinity()};
    g.data.resize(sizeof v);
    std::memcpy(g.data.data(), v, sizeof v);
    const ValueRange r = scanValueRange(g);
    EXPECT_EQ(r.min, 0.0);
    EXPECT_EQ(r.max, 0.0);
    EXPECT_EQ(r.nonFinite, 3u);
}

}  // namespace
}  // namespace ibatm
