// Tests for core/vdb_field.h and core/vdb_reader.h: a .vdb written here must sample
// exactly like the dense grid of the same values (SPEC §1–2), and bad files are refused.
#include "core/errors.h"
#include "core/openvdb_field.h"
#include "core/vdb_reader.h"
#include "core/volume.h"

#include "tests/unit/volume_test_util.h"

#include <gtest/gtest.h>
#include <openvdb/io/File.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

namespace ibatm {
namespace {

using test::contains;

constexpr double kSampleTolerance = 1e-5;  // float path vs double reference, values O(1)
constexpr double kExactTolerance = 1e-12;

const openvdb::Coord kMin(3, -2, 5), kMax(12, 6, 11);

/// Anisotropic voxels (0.5, 1, 2) translated by (1, 2, 3).
openvdb::math::Transform::Ptr axisAligned()
{
    openvdb::Mat4d m = openvdb::Mat4d::identity();
    m.setToScale(openvdb::Vec3d(0.5, 1.0, 2.0));
    m.setTranslation(openvdb::Vec3d(1, 2, 3));
    return openvdb::math::Transform::createLinearTransform(m);
}

/// A grid over [kMin, kMax] with about half the voxels active (the corners always, so
/// the bbox is exactly that) and a background below every active value.
template <class GridT>
typename GridT::Ptr makeGrid(unsigned seed)
{
    using ValueT = typename GridT::ValueType;
    auto grid = GridT::create(ValueT(-1));
    grid->setName("density");
    grid->setTransform(axisAligned());
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 5.0);
    auto acc = grid->getAccessor();
    for (int k = kMin.z(); k <= kMax.z(); ++k)
        for (int j = kMin.y(); j <= kMax.y(); ++j)
            for (int i = kMin.x(); i <= kMax.x(); ++i) {
                const bool corner = (i == kMin.x() || i == kMax.x()) && (j == kMin.y() || j == kMax.y()) &&
                                    (k == kMin.z() || k == kMax.z());
                const double v = u(rng);
                if (corner || rng() % 2) acc.setValue(openvdb::Coord(i, j, k), ValueT(v));
            }
    return grid;
}

/// The dense copy of `grid` over its bbox (inactive voxels read as the background).
template <class GridT>
std::shared_ptr<RawGrid> densify(const GridT& grid)
{
    auto raw = std::make_shared<RawGrid>();
    raw->dims = {kMax.x() - kMin.x() + 1, kMax.y() - kMin.y() + 1, kMax.z() - kMin.z() + 1};
    raw->spacing = {0.5, 1, 2};
    raw->type = VoxelType::Float64;
    raw->data.resize(raw->voxelCount() * sizeof(double));
    auto acc = grid.getConstAccessor();
    for (int64_t k = 0; k < raw->dims[2]; ++k)
        for (int64_t j = 0; j < raw->dims[1]; ++j)
            for (int64_t i = 0; i < raw->dims[0]; ++i) {
                const double v = double(acc.getValue(kMin.offsetBy(int(i), int(j), int(k))));
                std::memcpy(raw->data.data() + raw->linearIndex(i, j, k) * sizeof(double), &v, sizeof(double));
            }
    return raw;
}

std::string writeVdb(const test::TempDir& dir, const std::string& name, openvdb::GridPtrVec grids)
{
    openvdb::initialize();
    const std::string p = dir.file(name);
    openvdb::io::File file(p);
    file.write(grids);
    file.close();
    return p;
}

/// Trilinear interpolation of per-voxel quantities of the dense field, in double.
template <class F>
double trilinear(const std::array<int64_t, 3>& d, double x, double y, double z, F at)
{
    const double p[3] = {x, y, z};
    int64_t i0[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
        i0[a] = std::min<int64_t>(int64_t(std::floor(p[a])), std::max<int64_t>(d[a] - 2, 0));
        f[a] = p[a] - double(i0[a]);
    }
    double r = 0;
    for (int n = 0; n < 8; ++n) {
        const int di = n & 1, dj = (n >> 1) & 1, dk = n >> 2;
        const double w = (di ? f[0] : 1 - f[0]) * (dj ? f[1] : 1 - f[1]) * (dk ? f[2] : 1 - f[2]);
        if (w != 0) r += w * at(i0[0] + di, i0[1] + dj, i0[2] + dk);
    }
    return r;
}

template <class GridT>
void compareWithDense(unsigned seed)
{
    test::TempDir dir;
    auto grid = makeGrid<GridT>(seed);
    const std::string path = writeVdb(dir, "grid.vdb", {grid});
    auto vdb = readVdb(path, "", std::nullopt);
    DenseField dense(densify(*grid), std::nullopt);

    // Geometry and window.
    const VolumeGeometry& g = vdb->geometry();
    EXPECT_EQ(g.dims, dense.geometry().dims);
    EXPECT_EQ(g.indexMin, (std::array<int64_t, 3>{kMin.x(), kMin.y(), kMin.z()}));
    EXPECT_NEAR(g.spacing[0], 0.5, kExactTolerance);
    EXPECT_NEAR(g.spacing[2], 2.0, kExactTolerance);
    EXPECT_NEAR(g.origin[1], 2.0, kExactTolerance);
    EXPECT_EQ(vdb->stats().windowLo, -1.0);  // the background counts (SPEC §1)
    EXPECT_EQ(vdb->stats().windowLo, dense.stats().windowLo);
    EXPECT_EQ(vdb->stats().windowHi, dense.stats().windowHi);
    EXPECT_EQ(vdb->stats().voxels, size_t(grid->activeVoxelCount()));
    EXPECT_EQ(vdb->gridName(), "density");

    vdb->computeGradients();
    dense.computeGradients();
    EXPECT_NEAR(vdb->gradientMax(), dense.gradientMax(), kExactTolerance * dense.gradientMax());

    const auto d = dense.geometry().dims;
    auto sampler = vdb->sampler();
    const VdbField::Sampler copy = sampler;  // a copy samples the same, with its own accessors
    for (int64_t k = 0; k < d[2]; ++k)
        for (int64_t j = 0; j < d[1]; ++j)
            for (int64_t i = 0; i < d[0]; ++i) EXPECT_EQ(sampler.voxelDouble(i, j, k), dense.valueDouble(i, j, k));

    std::mt19937 rng(seed + 100);
    std::uniform_real_distribution<double> ux(0, double(d[0] - 1)), uy(0, double(d[1] - 1)), uz(0, double(d[2] - 1));
    const auto values = dense.normalisedValues();
    for (int t = 0; t < 500; ++t) {
        // Every 10th point sits on a voxel centre or the box's far faces.
        double x = ux(rng), y = uy(rng), z = uz(rng);
        if (t % 10 == 0) {
            x = std::round(x);
            y = double(d[1] - 1);
            z = std::round(z);
        }
        const double sDense = trilinear(d, x, y, z, [&](int64_t i, int64_t j, int64_t k) { return dense.valueDouble(i, j, k); });
        EXPECT_NEAR(sampler.valueDouble(x, y, z), sDense, kSampleTolerance);
        EXPECT_NEAR(sampler.value(float(x), float(y), float(z)), sDense, kSampleTolerance);
        EXPECT_NEAR(copy.value(float(x), float(y), float(z)), sDense, kSampleTolerance);
        const double sFloat = trilinear(d, x, y, z, [&](int64_t i, int64_t j, int64_t k) {
            return double(values[size_t(i + d[0] * (j + d[1] * k))]);
        });
        EXPECT_NEAR(sampler.value(float(x), float(y), float(z)), sFloat, kSampleTolerance);

        float gf[3];
        double gd[3];
        sampler.gradient(float(x), float(y), float(z), gf);
        sampler.gradientDouble(x, y, z, gd);
        for (int a = 0; a < 3; ++a) {
            const double ref = trilinear(d, x, y, z, [&](int64_t i, int64_t j, int64_t k) {
                return double(dense.gradientComponent(i, j, k, a));
            });
            EXPECT_NEAR(gf[a], ref, kSampleTolerance) << "axis " << a;
            EXPECT_NEAR(gd[a], ref, kSampleTolerance) << "axis " << a;
        }
    }
}

TEST(VdbFieldTest, FloatGridSamplesLikeItsDenseCopy) { compareWithDense<openvdb::FloatGrid>(1); }
TEST(VdbFieldTest, DoubleGridSamplesLikeItsDenseCopy) { compareWithDense<openvdb::DoubleGrid>(2); }

TEST(VdbFieldTest, SingleVoxelAxisHasZeroGradientComponent)
{
    test::TempDir dir;
    auto grid = openvdb::FloatGrid::create(0.0f);
    auto acc = grid->getAccessor();
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 3; ++j) acc.setValue(openvdb::Coord(i, j, 7), float(i * j));
    auto vdb = readVdb(writeVdb(dir, "slab.vdb", {grid}), "", std::nullopt);
    EXPECT_EQ(vdb->geometry().dims, (std::array<int64_t, 3>{4, 3, 1}));
    vdb->computeGradients();
    auto s = vdb->sampler();
    float g[3];
    s.gradient(1.5f, 1.0f, 0.0f, g);
    EXPECT_EQ(g[2], 0.0f);
    EXPECT_GT(g[0], 0.0f);
    // s = i j / 6; central difference in x at (1, 1): (2 - 0) / 6 / 2; G at the corner (3, 2).
    double gd[3];
    s.gradientDouble(1.0, 1.0, 0.0, gd);
    const double gMax = std::hypot((6.0 - 4.0) / 6.0, (6.0 - 3.0) / 6.0);
    EXPECT_NEAR(vdb->gradientMax(), gMax, kExactTolerance);
    EXPECT_NEAR(gd[0], (2.0 / 6.0 / 2.0) / gMax, kExactTolerance);
}

TEST(VdbFieldTest, NonFiniteVoxelsAndConfiguredWindow)
{
    test::TempDir dir;
    auto grid = openvdb::FloatGrid::create(0.0f);
    auto acc = grid->getAccessor();
    acc.setValue(openvdb::Coord(0, 0, 0), std::numeric_limits<float>::quiet_NaN());
    acc.setValue(openvdb::Coord(1, 0, 0), std::numeric_limits<float>::infinity());
    acc.setValue(openvdb::Coord(2, 0, 0), 4.0f);
    const std::string p = writeVdb(dir, "nan.vdb", {grid});
    auto vdb = readVdb(p, "", std::nullopt);
    EXPECT_EQ(vdb->stats().nonFinite, 2u);
    EXPECT_EQ(vdb->stats().windowLo, 0.0);
    EXPECT_EQ(vdb->stats().windowHi, 4.0);
    auto s = vdb->sampler();
    EXPECT_EQ(s.voxelDouble(0, 0, 0), 0.0);
    EXPECT_EQ(s.voxelDouble(1, 0, 0), 1.0);
    auto windowed = readVdb(p, "", std::array<double, 2>{2, 6});
    EXPECT_FALSE(windowed->stats().windowFromData);
    EXPECT_NEAR(windowed->sampler().voxelDouble(2, 0, 0), 0.5, kExactTolerance);
}

TEST(VdbFieldTest, BadFilesAndGridsAreIoErrors)
{
    test::TempDir dir;
    const std::string text = dir.writeText("text.vdb", "this is not a VDB file\n");
    EXPECT_TRUE(contains(test::messageOf<IoError>([&] { readVdb(text, "", std::nullopt); }), "text.vdb"));
    EXPECT_THROW(readVdb(dir.file("absent.vdb"), "", std::nullopt), IoError);

    auto vel = openvdb::Vec3SGrid::create();
    vel->setName("vel");
    vel->getAccessor().setValue(openvdb::Coord(0), openvdb::Vec3s(1, 0, 0));
    const std::string onlyVector = writeVdb(dir, "vel.vdb", {vel});
    std::string msg = test::messageOf<IoError>([&] { readVdb(onlyVector, "", std::nullopt); });
    EXPECT_TRUE(contains(msg, "no scalar")) << msg;
    EXPECT_TRUE(contains(msg, "vel (vec3s)")) << msg;

    auto density = makeGrid<openvdb::FloatGrid>(3);
    const std::string both = writeVdb(dir, "both.vdb", {vel, density});
    msg = test::messageOf<IoError>([&] { readVdb(both, "vel", std::nullopt); });
    EXPECT_TRUE(contains(msg, "vec3s")) << msg;
    EXPECT_TRUE(contains(msg, "density (float)")) << msg;
    msg = test::messageOf<IoError>([&] { readVdb(both, "temperature", std::nullopt); });
    EXPECT_TRUE(contains(msg, "no grid named \"temperature\"")) << msg;
    EXPECT_EQ(readVdb(both, "", std::nullopt)->gridName(), "density");  // the first scalar grid
    EXPECT_EQ(readVdb(both, "density", std::nullopt)->gridName(), "density");

    auto rotated = makeGrid<openvdb::FloatGrid>(4);
    rotated->transform().preRotate(0.3, openvdb::math::Z_AXIS);
    msg = test::messageOf<IoError>([&] { readVdb(writeVdb(dir, "rot.vdb", {rotated}), "", std::nullopt); });
    EXPECT_TRUE(contains(msg, "rotated")) << msg;

    auto empty = openvdb::FloatGrid::create(0.0f);
    msg = test::messageOf<IoError>([&] { readVdb(writeVdb(dir, "empty.vdb", {empty}), "", std::nullopt); });
    EXPECT_TRUE(contains(msg, "no active voxels")) << msg;
}

}  // namespace
}  // namespace ibatm
