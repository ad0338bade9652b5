// Tests for loadVolume() (core/volume_loader.cpp): the `volume` map of SPEC §8.
#include "core/checksum.h"
#include "core/errors.h"
#include "core/memory_limit.h"
#include "core/param_dict.h"
#include "core/openvdb_field.h"
#include "core/volume.h"

#include "tests/unit/volume_test_util.h"

#include <gtest/gtest.h>
#include <xxhash.h>
#include <openvdb/io/File.h>

#include <cstdlib>

namespace ibatm {
namespace {

std::vector<float> floats(const VoxelArray& v) { return {v.begin(), v.end()}; }

using test::contains;
using test::encode;

constexpr double kValueTolerance = 1e-7;

class VolumeLoaderTest : public ::testing::Test {
protected:
    /// Loads `yaml` as the `volume` map of a config in mDir.
    Volume load(const std::string& yaml, SourceChecksum checksum = SourceChecksum::Compute)
    {
        mRoot = std::make_unique<ParamDict>(YAML::Load("volume: " + yaml),
                                            std::make_shared<ConfigOrigin>(ConfigOrigin{"cfg.yaml", {}}));
        ParamDict& v = mRoot->child("volume");
        Volume vol = loadVolume(v, mDir.path().string(), checksum);
        mRoot->checkUnused();
        return vol;
    }
    std::string configError(const std::string& yaml)
    {
        return test::messageOf<ConfigError>([&] { load(yaml); });
    }

    test::TempDir mDir;
    std::unique_ptr<ParamDict> mRoot;
};

TEST_F(VolumeLoaderTest, RawFileWithAllKeys)
{
    mDir.write("sub/v.raw", encode(std::vector<uint16_t>{0, 100, 200, 400}, true));
    const Volume vol = load("{path: sub/v.raw, dims: [2, 2, 1], type: uint16, endian: big, "
                            "spacing: [0.5, 2, 1], origin: [1, 2, 3], window: [100, 300]}");
    ASSERT_TRUE(vol.dense);
    EXPECT_FALSE(vol.vdb);
    EXPECT_EQ(vol.geometry().dims, (std::array<int64_t, 3>{2, 2, 1}));
    EXPECT_EQ(vol.geometry().spacing, (std::array<double, 3>{0.5, 2, 1}));
    EXPECT_EQ(vol.geometry().origin, (std::array<double, 3>{1, 2, 3}));
    EXPECT_EQ(floats(vol.dense->normalisedValues()), (std::vector<float>{0, 0, 0.5f, 1}));
    const VolumeStats& st = vol.stats();
    EXPECT_FALSE(st.windowFromData);
    EXPECT_EQ(st.dataMax, 400.0);
    EXPECT_EQ(st.voxels, 4u);
    EXPECT_TRUE(contains(st.source, "v.raw")) << st.source;
    EXPECT_EQ(st.checksum.size(), std::string("xxh3:").size() + 16);
}

TEST_F(VolumeLoaderTest, AVolumeLoadedWithoutItsChecksumHasNoneAndTheSameVoxels)
{
    mDir.write("v.raw", encode(std::vector<uint16_t>{0, 100, 200, 400}, false));
    mDir.writeText("n.nhdr", "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 2 2 1\nencoding: raw\n"
                             "endian: little\ndata file: v.raw\n");
    for (const std::string yaml : {"{path: v.raw, dims: [2, 2, 1], type: uint16}", "{path: n.nhdr}"}) {
        SCOPED_TRACE(yaml);
        const Volume with = load(yaml), without = load(yaml, SourceChecksum::Skip);
        EXPECT_FALSE(with.stats().checksum.empty());
        EXPECT_TRUE(without.stats().checksum.empty());
        EXPECT_EQ(floats(with.dense->normalisedValues()), floats(without.dense->normalisedValues()));
    }
}

TEST_F(VolumeLoaderTest, ChecksumIsXxh3OfTheFileBytes)
{
    mDir.writeText("a.raw", "a");
    const std::string a = load("{path: a.raw, dims: [1, 1, 1], type: uint8}").stats().checksum;
    char want[32];
    std::snprintf(want, sizeof want, "xxh3:%016llx", static_cast<unsigned long long>(XXH3_64bits("a", 1)));
    EXPECT_EQ(a, want);
    mDir.writeText("b.raw", "b");
    EXPECT_NE(load("{path: b.raw, dims: [1, 1, 1], type: uint8}").stats().checksum, a);
    // Files are hashed one after another, across the reader's 4 MiB chunks.
    std::string big(9u << 20, 'x');
    for (size_t i = 0; i < big.size(); i += 4097) big[i] = char(i % 251);
    mDir.writeText("big1", big.substr(0, 5u << 20));
    mDir.writeText("big2", big.substr(5u << 20));
    std::snprintf(want, sizeof want, "xxh3:%016llx", static_cast<unsigned long long>(XXH3_64bits(big.data(), big.size())));
    EXPECT_EQ(checksumFiles({mDir.file("big1"), mDir.file("big2")}), want);
    // A raw file's voxels are digested where they were read to, with its header from the
    // file: the same digest as the whole file's, in either byte order.
    const std::string header = "HDR" + big.substr(0, 6000);
    mDir.writeText("h.raw", header + big.substr(0, 2u << 20));
    const std::string whole = checksumFiles({mDir.file("h.raw")});
    for (const char* order : {"little", "big"})
        EXPECT_EQ(load("{path: h.raw, dims: [1024, 512, 2], type: uint16, endian: " + std::string(order) +
                       ", header_bytes: " + std::to_string(header.size()) + "}")
                      .stats()
                      .checksum,
                  whole)
            << order;
    EXPECT_EQ(checksumFileWithTail(mDir.file("h.raw"), reinterpret_cast<const std::byte*>(big.data()), 2u << 20), whole);
    EXPECT_THROW(checksumFileWithTail(mDir.file("a.raw"), reinterpret_cast<const std::byte*>(big.data()), 2), IoError);
}

TEST_F(VolumeLoaderTest, RawNeedsDimsAndType)
{
    mDir.write("v.raw", {1, 2});
    std::string msg = configError("{path: v.raw, type: uint8}");
    EXPECT_TRUE(contains(msg, "cfg.yaml:1")) << msg;
    EXPECT_TRUE(contains(msg, "volume.dims")) << msg;
    msg = configError("{path: v.raw, dims: [2, 1, 1]}");
    EXPECT_TRUE(contains(msg, "volume.type")) << msg;
    msg = configError("{path: v.raw, dims: [2, 1, 1], type: uint9}");
    EXPECT_TRUE(contains(msg, "uint8")) << msg;
    EXPECT_TRUE(contains(configError("{path: v.raw, dims: [2, 0, 1], type: uint8}"), "volume.dims"));
    EXPECT_TRUE(contains(configError("{path: v.raw, dims: [2, 1, 1], type: uint8, endian: middle}"), "volume.endian"));
    EXPECT_TRUE(contains(configError("{path: v.raw, dims: [2, 1, 1], type: uint8, header_bytes: -1}"), "volume.header_bytes"));
    // The file itself disagrees: an IoError naming the file.
    const std::string io = test::messageOf<IoError>([&] { load("{path: v.raw, dims: [3, 1, 1], type: uint8}"); });
    EXPECT_TRUE(contains(io, "v.raw")) << io;
}

TEST_F(VolumeLoaderTest, CommonKeysAreValidated)
{
    mDir.write("v.raw", {1, 2});
    const std::string base = "path: v.raw, dims: [2, 1, 1], type: uint8, ";
    EXPECT_TRUE(contains(configError("{" + base + "spacing: [1, 0, 1]}"), "volume.spacing"));
    EXPECT_TRUE(contains(configError("{" + base + "spacing: [1, 1]}"), "volume.spacing"));
    EXPECT_TRUE(contains(configError("{" + base + "spacing: [1, .nan, 1]}"), "volume.spacing"));
    EXPECT_TRUE(contains(configError("{" + base + "window: [3, 3]}"), "volume.window"));
    EXPECT_TRUE(contains(configError("{" + base + "window: [0, .inf]}"), "volume.window"));
    EXPECT_TRUE(contains(configError("{" + base + "origin: [0, 0]}"), "volume.origin"));
    EXPECT_TRUE(contains(configError("{" + base + "colour: red}"), "volume.colour"));  // unknown key
}

TEST_F(VolumeLoaderTest, GradientLayoutAndMemoryBudget)
{
    const uint64_t gib = uint64_t(1) << 30;
    Volume vol = load("{generator: sphere, size: 5, radius: 1, gradients: stencil, memory_budget: 2GiB}");
    EXPECT_EQ(vol.dense->gradientPolicy().choice, GradientPolicy::Choice::Stencil);
    EXPECT_EQ(vol.dense->gradientPolicy().budgetBytes, 2 * gib);
    vol = load("{generator: sphere, size: 5, radius: 1}");
    EXPECT_EQ(vol.dense->gradientPolicy().choice, GradientPolicy::Choice::Auto);
    EXPECT_EQ(vol.dense->gradientPolicy().budgetBytes, 0u);  // defaultMemoryBudget()
    EXPECT_EQ(parseMemorySize("512MiB", gib), uint64_t(512) << 20);
    EXPECT_EQ(parseMemorySize("1000", gib), 1000u);
    EXPECT_EQ(parseMemorySize("25%", 4 * gib), gib);
    EXPECT_EQ(parseMemorySize("1.5G", gib), 3 * gib / 2);
    for (const char* bad : {"lots", "-1GiB", "0", "12 parsecs", ""}) EXPECT_FALSE(parseMemorySize(bad, gib)) << bad;
    std::string msg = configError("{generator: sphere, size: 5, radius: 1, memory_budget: lots}");
    EXPECT_TRUE(contains(msg, "cfg.yaml")) << msg;
    EXPECT_TRUE(contains(msg, "volume.memory_budget")) << msg;
    msg = configError("{generator: sphere, size: 5, radius: 1, gradients: fast}");
    EXPECT_TRUE(contains(msg, "volume.gradients")) << msg;
}

TEST_F(VolumeLoaderTest, TheDefaultBudgetIsHalfTheMemoryLimit)
{
    // One notion of the memory a process may use: the budget follows IBATM_MEMORY_LIMIT,
    // and so does a budget given as a percentage.
    const char* was = std::getenv("IBATM_MEMORY_LIMIT");
    const std::string saved = was ? was : "";
    ::setenv("IBATM_MEMORY_LIMIT", "4G", 1);
    EXPECT_EQ(memoryLimitBytes(), uint64_t(4) << 30);
    EXPECT_EQ(defaultMemoryBudget(), uint64_t(2) << 30);
    const Volume vol = load("{generator: sphere, size: 5, radius: 1, memory_budget: 25%}");
    EXPECT_EQ(vol.dense->gradientPolicy().budgetBytes, uint64_t(1) << 30);
    if (was)
        ::setenv("IBATM_MEMORY_LIMIT", saved.c_str(), 1);
    else
        ::unsetenv("IBATM_MEMORY_LIMIT");
    EXPECT_EQ(defaultMemoryBudget(), memoryLimitBytes() / 2);
}

TEST_F(VolumeLoaderTest, SourceChoiceAndExtensions)
{
    EXPECT_TRUE(contains(configError("{}"), "volume.path"));
    EXPECT_TRUE(contains(configError("{path: v.raw, generator: sphere}"), "not both"));
    const std::string msg = configError("{path: volume.tiff}");
    EXPECT_TRUE(contains(msg, "volume.path")) << msg;
    EXPECT_TRUE(contains(msg, ".tiff")) << msg;
    EXPECT_THROW(load("{path: missing.raw, dims: [1, 1, 1], type: uint8}"), IoError);
}

TEST_F(VolumeLoaderTest, KeysOfOtherFormatsAreRejected)
{
    EXPECT_TRUE(contains(configError("{path: x.vdb, dims: [1, 1, 1]}"), "applies to raw files"));
    EXPECT_TRUE(contains(configError("{path: x.nrrd, type: uint8}"), "applies to raw files only"));
    EXPECT_TRUE(contains(configError("{path: x.raw, grid: density}"), "applies to .vdb files only"));
    EXPECT_TRUE(contains(configError("{path: x.raw, size: 4}"), "applies to generators only"));
    EXPECT_TRUE(contains(configError("{generator: sphere, endian: big}"), "volume.endian"));
    EXPECT_TRUE(contains(configError("{generator: marschner_lobb, radius: 0.5}"), "applies to the sphere generator only"));
    EXPECT_TRUE(contains(configError("{generator: ml}"), "marschner_lobb"));
}

TEST_F(VolumeLoaderTest, GeneratorsLoadWithConfigSpacing)
{
    const Volume vol = load("{generator: sphere, size: 5, radius: 1, spacing: [1, 2, 3]}");
    ASSERT_TRUE(vol.dense);
    EXPECT_EQ(vol.geometry().dims, (std::array<int64_t, 3>{5, 5, 5}));
    EXPECT_EQ(vol.geometry().spacing, (std::array<double, 3>{1, 2, 3}));
    EXPECT_NEAR(vol.dense->normalisedValue(vol.dense->raw().linearIndex(2, 2, 2)), 1.0, kValueTolerance);
    EXPECT_TRUE(vol.stats().checksum.empty());
    EXPECT_TRUE(contains(vol.stats().source, "generator sphere 5x5x5")) << vol.stats().source;
    // The resolved config states the geometry in use.
    EXPECT_EQ(mRoot->child("volume").resolved()["origin"].size(), 3u);
}

TEST_F(VolumeLoaderTest, NrrdSpacingCanBeOverridden)
{
    const std::string header = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 1 1\nspacings: 3 4 5\nencoding: raw\n\n";
    std::vector<unsigned char> bytes(header.begin(), header.end());
    bytes.push_back(10);
    bytes.push_back(20);
    mDir.write("v.nrrd", bytes);
    Volume vol = load("{path: v.nrrd}");
    EXPECT_EQ(vol.geometry().spacing, (std::array<double, 3>{3, 4, 5}));
    EXPECT_EQ(floats(vol.dense->normalisedValues()), (std::vector<float>{0, 1}));
    vol = load("{path: v.nrrd, spacing: [1, 1, 1]}");
    EXPECT_EQ(vol.geometry().spacing, (std::array<double, 3>{1, 1, 1}));
    vol.computeGradients();
    EXPECT_TRUE(vol.dense->hasGradients());
}

TEST_F(VolumeLoaderTest, VdbFileWithGridAndOverrides)
{
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("smoke");
    grid->getAccessor().setValue(openvdb::Coord(4, 5, 6), 2.0f);
    grid->getAccessor().setValue(openvdb::Coord(5, 5, 6), 4.0f);
    openvdb::io::File file(mDir.file("s.vdb"));
    file.write({grid});
    file.close();

    Volume vol = load("{path: s.vdb}");
    ASSERT_TRUE(vol.vdb);
    EXPECT_EQ(vol.geometry().dims, (std::array<int64_t, 3>{2, 1, 1}));
    EXPECT_EQ(vol.geometry().indexMin, (std::array<int64_t, 3>{4, 5, 6}));
    EXPECT_EQ(vol.stats().voxels, 2u);
    EXPECT_TRUE(contains(vol.stats().source, "grid smoke")) << vol.stats().source;
    EXPECT_FALSE(vol.stats().checksum.empty());
    EXPECT_EQ(mRoot->child("volume").resolved()["grid"].as<std::string>(), "smoke");

    vol = load("{path: s.vdb, grid: smoke, spacing: [2, 2, 2], origin: [1, 1, 1], window: [0, 8]}");
    EXPECT_EQ(vol.geometry().spacing, (std::array<double, 3>{2, 2, 2}));
    EXPECT_EQ(vol.geometry().toWorld({0, 0, 0}), (std::array<double, 3>{9, 11, 13}));
    EXPECT_NEAR(vol.vdb->sampler().voxelDouble(1, 0, 0), 0.5, kValueTolerance);
    vol.computeGradients();
    EXPECT_TRUE(vol.vdb->hasGradients());
    EXPECT_THROW(load("{path: s.vdb, grid: density}"), IoError);
}

}  // namespace
}  // namespace ibatm
