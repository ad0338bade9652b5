// Tests for DenseField (core/volume.h, core/dense_field.cpp): SPEC §1 normalisation and
// SPEC §2 gradients, checked against an independent numpy.gradient written out here.
#include "core/errors.h"
#include "core/generators.h"
#include "core/macro_grid.h"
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

std::vector<float> floats(const VoxelArray& v) { return {v.begin(), v.end()}; }

constexpr double kGradientTolerance = 1e-6;  // ∇s/G stored as float
constexpr double kValueTolerance = 1e-7;     // s stored as float
constexpr double kDoubleTolerance = 1e-15;   // s computed in double

std::shared_ptr<RawGrid> floatGrid(const std::array<int64_t, 3>& dims, const std::vector<float>& v,
                                   const std::array<double, 3>& spacing = {1, 1, 1})
{
    auto g = std::make_shared<RawGrid>();
    g->dims = dims;
    g->spacing = spacing;
    g->type = VoxelType::Float32;
    g->data.resize(v.size() * sizeof(float));
    std::memcpy(g->data.data(), v.data(), g->data.size());
    return g;
}

/// numpy.gradient(s, *spacing, edge_order=1) for s indexed [x][y][z] here, x fastest in
/// memory; returns 3 doubles per voxel (0 along a single-voxel axis, where numpy raises).
std::vector<double> numpyGradient(const std::vector<double>& s, const std::array<int64_t, 3>& d,
                                  const std::array<double, 3>& h)
{
    std::vector<double> g(3 * s.size(), 0.0);
    auto idx = [&](int64_t i, int64_t j, int64_t k) { return size_t(i + d[0] * (j + d[1] * k)); };
    for (int64_t k = 0; k < d[2]; ++k)
        for (int64_t j = 0; j < d[1]; ++j)
            for (int64_t i = 0; i < d[0]; ++i) {
                const int64_t c[3] = {i, j, k};
                for (int a = 0; a < 3; ++a) {
                    if (d[a] == 1) continue;
                    int64_t lo[3] = {i, j, k}, hi[3] = {i, j, k};
                    double dist;
                    if (c[a] == 0) {
                        hi[a] = 1;
                        dist = h[a];
                    } else if (c[a] == d[a] - 1) {
                        lo[a] = c[a] - 1;
                        dist = h[a];
                    } else {
                        lo[a] = c[a] - 1;
                        hi[a] = c[a] + 1;
                        dist = 2 * h[a];
                    }
                    g[3 * idx(i, j, k) + size_t(a)] = (s[idx(hi[0], hi[1], hi[2])] - s[idx(lo[0], lo[1], lo[2])]) / dist;
                }
            }
    return g;
}

/// Compares DenseField's ∇s/G and G with the reference on a random grid.
void checkGradients(const std::array<int64_t, 3>& dims, const std::array<double, 3>& spacing, unsigned seed)
{
    SCOPED_TRACE(std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-3.0f, 5.0f);
    std::vector<float> v(size_t(dims[0] * dims[1] * dims[2]));
    for (auto& x : v) x = u(rng);
    DenseField f(floatGrid(dims, v, spacing), std::nullopt);
    f.computeGradients();

    std::vector<double> s(v.size());
    for (size_t i = 0; i < v.size(); ++i) s[i] = normaliseValue(v[i], f.stats().windowLo, f.stats().windowHi);
    const auto ref = numpyGradient(s, dims, spacing);
    double gMax = 0;
    for (size_t i = 0; i < v.size(); ++i)
        gMax = std::max(gMax, std::sqrt(ref[3 * i] * ref[3 * i] + ref[3 * i + 1] * ref[3 * i + 1] + ref[3 * i + 2] * ref[3 * i + 2]));
    EXPECT_NEAR(f.gradientMax(), gMax, kGradientTolerance * gMax);
    for (size_t i = 0; i < ref.size(); ++i) {
        const int64_t voxel = int64_t(i / 3), x = voxel % dims[0], y = voxel / dims[0] % dims[1],
                      z = voxel / (dims[0] * dims[1]);
        EXPECT_NEAR(f.gradientComponent(x, y, z, int(i % 3)), gMax > 0 ? ref[i] / gMax : 0.0, kGradientTolerance)
            << "component " << i;
    }
}

TEST(DenseFieldTest, GradientMatchesNumpyOnRandomGrids)
{
    checkGradients({1, 1, 7}, {1, 1, 1}, 1);
    checkGradients({1, 6, 1}, {1, 0.5, 1}, 2);
    checkGradients({2, 2, 2}, {1, 1, 1}, 3);
    checkGradients({5, 4, 3}, {0.5, 2.0, 3.25}, 4);  // anisotropic
    checkGradients({7, 1, 5}, {1.5, 1, 0.25}, 5);
    checkGradients({9, 8, 7}, {1, 1, 1}, 6);
    checkGradients({70, 66, 3}, {1, 1, 1}, 7);  // padded rows and slabs
}

TEST(DenseFieldTest, AVolumeRenderedOnceSkipsPackedRecordsPastTheirLimit)
{
    // Zero-filled uint8 grids: a 300³ volume's records stay under kOneRenderPackedBytes,
    // a 340³ volume's pass it.
    auto field = [](int64_t n, GradientPolicy policy) {
        auto g = std::make_shared<RawGrid>();
        g->dims = {n, n, n};
        g->type = VoxelType::UInt8;
        g->data.resize(size_t(n * n * n));
        DenseField f(g, std::nullopt);
        policy.budgetBytes = uint64_t(64) << 30;  // the budget allows either
        f.setGradientPolicy(policy);
        return f.chooseGradientLayout();
    };
    ASSERT_LT(DenseField::packedBytesFor({300, 300, 300}), kOneRenderPackedBytes);
    ASSERT_GT(DenseField::packedBytesFor({340, 340, 340}), kOneRenderPackedBytes);
    GradientPolicy automatic, once, packedOnce;
    once.rendersOnce = packedOnce.rendersOnce = true;
    packedOnce.choice = GradientPolicy::Choice::Packed;
    EXPECT_EQ(field(340, automatic), GradientLayout::Packed);
    EXPECT_EQ(field(300, once), GradientLayout::Packed);
    EXPECT_EQ(field(340, once), GradientLayout::Stencil);
    EXPECT_EQ(field(340, packedOnce), GradientLayout::Packed);  // asked for: kept
}

TEST(DenseFieldTest, PackedStridesSpreadRowsAndSlabsOverCacheSets)
{
    // Short rows and small slabs stay unpadded.
    EXPECT_EQ(packedStridesFor({17, 9, 5}), (std::array<int64_t, 3>{1, 17, 153}));
    for (const std::array<int64_t, 3> d : {std::array<int64_t, 3>{256, 256, 256}, {512, 512, 100}, {70, 66, 3},
                                           {100, 300, 7}, {64, 64, 64}}) {
        const auto st = packedStridesFor(d);
        SCOPED_TRACE(std::to_string(d[0]) + "x" + std::to_string(d[1]));
        EXPECT_GE(st[1], d[0]);
        EXPECT_EQ(st[1] % 4, 0);          // rows start on a cache line
        EXPECT_EQ(st[1] / 4 % 2, 1);      // an odd number of lines per row
        EXPECT_LE(st[1], d[0] + 8);
        EXPECT_GE(st[2], st[1] * d[1]);
        EXPECT_EQ(st[2] % 4, 0);
        EXPECT_EQ(st[2] / 4 % 64, 8);     // slabs 8 lines past a multiple of 64
        EXPECT_LT(st[2], st[1] * d[1] + 4 * 64);
    }
}

TEST(DenseFieldTest, GradientByHand)
{
    // s = [0, 0.25, 1] (window [0, 4]) along x with spacing 2:
    // numpy.gradient -> [0.125, 0.25, 0.375]; G = 0.375 -> [1/3, 2/3, 1].
    DenseField f(floatGrid({3, 1, 1}, {0, 1, 4}, {2, 1, 1}), std::nullopt);
    f.computeGradients();
    EXPECT_NEAR(f.gradientMax(), 0.375, kGradientTolerance);
    auto g = [&](size_t i) { return f.gradientComponent(int64_t(i / 3), 0, 0, int(i % 3)); };
    EXPECT_NEAR(g(0), 1.0 / 3.0, kGradientTolerance);
    EXPECT_NEAR(g(3), 2.0 / 3.0, kGradientTolerance);
    EXPECT_NEAR(g(6), 1.0, kGradientTolerance);
    for (size_t i : {1, 2, 4, 5, 7, 8}) EXPECT_EQ(g(i), 0.0f);
    // The packed layout carries s beside the gradient.
    for (size_t v = 0; v < 3; ++v) EXPECT_EQ(f.valueGradients()[4 * v], f.normalisedValue(v));
    // Idempotent.
    const float* packed = f.valueGradients().data();
    f.computeGradients();
    EXPECT_EQ(f.valueGradients().data(), packed);
    EXPECT_EQ(f.valueGradients().size(), 16u);  // 3 voxels + one record
}

TEST(DenseFieldTest, ConstantFieldHasZeroValuesAndGradients)
{
    DenseField f(floatGrid({3, 3, 3}, std::vector<float>(27, 2.5f)), std::nullopt);
    EXPECT_EQ(f.stats().windowLo, 2.5);
    EXPECT_EQ(f.stats().windowHi, 2.5);
    for (float s : f.normalisedValues()) EXPECT_EQ(s, 0.0f);  // hi == lo gives s = 0
    f.computeGradients();
    EXPECT_EQ(f.gradientMax(), 0.0);
    for (float c : f.valueGradients()) EXPECT_EQ(c, 0.0f);
}

TEST(DenseFieldTest, GradientIgnoresThreadCount)
{
    const RawGrid ml = makeMarschnerLobb({33, 31, 29});
    auto one = std::make_shared<RawGrid>(ml), many = std::make_shared<RawGrid>(ml);
    DenseField a(one, std::nullopt), b(many, std::nullopt);
    {
        tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
        a.computeGradients();
    }
    b.computeGradients();
    EXPECT_EQ(a.gradientMax(), b.gradientMax());
    EXPECT_EQ(a.valueGradients(), b.valueGradients());
}

TEST(DenseFieldTest, ThePackingPassGivesTheSkippingCellsAndZeroGaps)
{
    // Freed memory full of garbage first, so that the uninitialised layout may reuse it.
    { VoxelArray junk(size_t(1) << 20, std::numeric_limits<float>::quiet_NaN()); }
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> u(-3.0f, 5.0f);
    const std::array<int64_t, 3> dims{70, 21, 19};  // padded rows
    std::vector<float> v(size_t(dims[0] * dims[1] * dims[2]));
    for (float& x : v) x = u(rng);
    DenseField f(floatGrid(dims, v, {1, 0.5, 2}), std::nullopt);
    f.setGradientPolicy({GradientPolicy::Choice::Packed, 0});
    EXPECT_TRUE(f.gradientCells().empty());
    f.computeGradients();
    const auto& st = f.stats();
    const auto cells = cellRanges(f.raw(), st.windowLo, st.windowHi, f.gradientMax(), MacroGrid::kCell);
    ASSERT_EQ(f.gradientCells().size(), cells.size());
    for (size_t c = 0; c < cells.size(); ++c) {
        EXPECT_EQ(f.gradientCells()[c].sMin, cells[c].sMin);
        EXPECT_EQ(f.gradientCells()[c].sMax, cells[c].sMax);
        EXPECT_EQ(f.gradientCells()[c].gMax, cells[c].gMax);
    }
    const auto& p = f.packedStrides();
    const auto& rec = f.valueGradients();
    ASSERT_EQ(rec.size(), 4 * size_t(packedRecordCount(dims, p)));
    for (size_t r = 0; r < rec.size() / 4; ++r) {
        const int64_t k = int64_t(r) / p[2], j = (int64_t(r) % p[2]) / p[1], i = int64_t(r) % p[1];
        if (i < dims[0] && j < dims[1] && k < dims[2]) continue;
        for (int c = 0; c < 4; ++c) ASSERT_EQ(rec[4 * r + size_t(c)], 0.0f) << "record " << r;
    }
    // MacroGrid takes those cells; the stencil layout has none and MacroGrid makes them.
    const MacroGrid fromPacking(f);
    DenseField stencil(floatGrid(dims, v, {1, 0.5, 2}), std::nullopt);
    stencil.setGradientPolicy({GradientPolicy::Choice::Stencil, 0});
    stencil.computeGradients();
    EXPECT_TRUE(stencil.gradientCells().empty());
    const MacroGrid fromVoxels(stencil);
    for (int level = 0; level < MacroGrid::kLevels; ++level) {
        const auto& n = fromPacking.cells(level);
        ASSERT_EQ(n, fromVoxels.cells(level));
        for (int64_t z = 0; z < n[2]; ++z)
            for (int64_t y = 0; y < n[1]; ++y)
                for (int64_t x = 0; x < n[0]; ++x) {
                    EXPECT_EQ(fromPacking.range(level, x, y, z).sMin, fromVoxels.range(level, x, y, z).sMin);
                    EXPECT_EQ(fromPacking.range(level, x, y, z).sMax, fromVoxels.range(level, x, y, z).sMax);
                    EXPECT_EQ(fromPacking.range(level, x, y, z).gMax, fromVoxels.range(level, x, y, z).gMax);
                }
    }
}

TEST(DenseFieldTest, WindowFromFiniteDataAndNonFiniteRules)
{
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    DenseField f(floatGrid({6, 1, 1}, {nan, inf, -inf, -2.0f, 0.0f, 6.0f}), std::nullopt);
    const VolumeStats& st = f.stats();
    EXPECT_EQ(st.nonFinite, 3u);
    EXPECT_EQ(st.voxels, 6u);
    EXPECT_EQ(st.dataMin, -2.0);
    EXPECT_EQ(st.dataMax, 6.0);
    EXPECT_TRUE(st.windowFromData);
    const auto s = f.normalisedValues();
    EXPECT_EQ(s[0], 0.0f);  // NaN
    EXPECT_EQ(s[1], 1.0f);  // +Inf
    EXPECT_EQ(s[2], 0.0f);  // -Inf
    EXPECT_EQ(s[3], 0.0f);
    EXPECT_NEAR(s[4], 0.25, kValueTolerance);
    EXPECT_EQ(s[5], 1.0f);
    EXPECT_NEAR(f.valueDouble(4, 0, 0), 0.25, kDoubleTolerance);
}

TEST(DenseFieldTest, ConfiguredWindowClamps)
{
    DenseField f(floatGrid({4, 1, 1}, {0, 10, 20, 30}), std::array<double, 2>{10, 20});
    EXPECT_FALSE(f.stats().windowFromData);
    EXPECT_EQ(f.stats().dataMin, 0.0);
    EXPECT_EQ(f.stats().dataMax, 30.0);
    EXPECT_EQ(floats(f.normalisedValues()), (std::vector<float>{0, 0, 1, 1}));
    EXPECT_THROW(DenseField(floatGrid({1, 1, 1}, {0}), std::array<double, 2>{1, 1}), ValueError);
}

TEST(DenseFieldTest, AllNonFiniteGivesAnEmptyWindow)
{
    const float nan = std::numeric_limits<float>::quiet_NaN();
    DenseField f(floatGrid({2, 1, 1}, {nan, std::numeric_limits<float>::infinity()}), std::nullopt);
    EXPECT_EQ(f.stats().nonFinite, 2u);
    EXPECT_EQ(f.stats().windowLo, 0.0);
    EXPECT_EQ(f.stats().windowHi, 0.0);
    EXPECT_EQ(floats(f.normalisedValues()), (std::vector<float>{0, 1}));
}

TEST(DenseFieldTest, IntegerTypesAndGeometry)
{
    auto g = std::make_shared<RawGrid>();
    g->dims = {2, 1, 1};
    g->type = VoxelType::Int16;
    g->spacing = {0.5, 2, 3};
    g->origin = {1, 2, 3};
    const int16_t v[2] = {-100, 300};
    g->data.resize(4);
    std::memcpy(g->data.data(), v, 4);
    DenseField f(g, std::nullopt);
    EXPECT_EQ(floats(f.normalisedValues()), (std::vector<float>{0, 1}));
    EXPECT_EQ(f.geometry().dims, g->dims);
    EXPECT_EQ(f.geometry().spacing, g->spacing);
    EXPECT_EQ(f.geometry().origin, g->origin);
    EXPECT_EQ(f.geometry().indexMin, (std::array<int64_t, 3>{0, 0, 0}));
    // A grid whose bytes do not match its dims is a programming error caught early.
    g->data.pop_back();
    EXPECT_THROW(DenseField(g, std::nullopt), ValueError);
}

}  // namespace
}  // namespace ibatm
