// Memory-mapped volume files (core/mapped_file.h): a mapped raw or NRRD file holds the
// same voxels as a read one, only files in host byte order without encoding are mapped,
// the slack past the data reads as readable bytes, and both render the same image.
#include "core/nrrd_reader.h"
#include "core/param_dict.h"
#include "core/raw_reader.h"
#include "core/renderer.h"
#include "core/volume.h"

#include "tests/common/test_volumes.h"
#include "tests/unit/volume_test_util.h"

#include <gtest/gtest.h>

#include <random>

namespace ibatm {
namespace {

std::vector<unsigned char> randomBytes(size_t n, uint32_t seed)
{
    std::mt19937 rng(seed);
    std::vector<unsigned char> b(n);
    for (auto& x : b) x = (unsigned char)(rng() & 0xff);
    return b;
}

TEST(MappedFile, RawFilesInHostOrderAreMappedWithTheReadBytes)
{
    test::TempDir dir;
    // 4096-byte data ending on a page boundary, and odd headers that start mid-page.
    for (const uint64_t header : {uint64_t(0), uint64_t(8), uint64_t(7), uint64_t(4092), uint64_t(4093)}) {
        for (const VoxelType type : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32}) {
            const std::array<int64_t, 3> dims{16, 8, int64_t(32 / voxelTypeSize(type))};
            const size_t bytes = size_t(dims[0] * dims[1] * dims[2]) * voxelTypeSize(type);
            ASSERT_EQ(bytes, 4096u);
            const std::string p = dir.write("v" + std::to_string(header) + voxelTypeName(type) + ".raw",
                                            randomBytes(header + bytes, uint32_t(header) + uint32_t(type)));
            const RawLayout layout{dims, type, false, header};
            const RawGrid mapped = readRawFile(p, layout), read = readRawFile(p, layout, FileAccess::Read);
            // Voxels at an offset that is not a multiple of their size are read (and aligned).
            EXPECT_EQ(mapped.data.isView(), header % voxelTypeSize(type) == 0) << voxelTypeName(type) << " " << header;
            EXPECT_FALSE(read.data.isView());
            EXPECT_TRUE(mapped.data == read.data) << voxelTypeName(type) << " header " << header;
            for (size_t i = 0; i < mapped.voxelCount(); i += 97) EXPECT_EQ(mapped.at(i), read.at(i));
            // The slack is readable (the anonymous page after the last file page).
            unsigned sum = 0;
            for (size_t i = 0; i < VoxelBytes::kSlack; ++i) sum += unsigned(mapped.data.data()[bytes + i]);
            EXPECT_GE(sum, 0u);
        }
    }
}

TEST(MappedFile, OtherEndianDataIsConvertedNotMapped)
{
    test::TempDir dir;
    const std::string p = dir.write("big.raw", {0x01, 0x02, 0x03, 0x04});
    const RawGrid g = readRawFile(p, {{2, 1, 1}, VoxelType::UInt16, true, 0});
    EXPECT_FALSE(g.data.isView());
    EXPECT_EQ(g.at(0), double(0x0102));
    EXPECT_EQ(g.at(1), double(0x0304));
    // One-byte voxels have no byte order: mapped whatever the config says.
    EXPECT_TRUE(readRawFile(p, {{4, 1, 1}, VoxelType::UInt8, true, 0}).data.isView());
}

TEST(MappedFile, AViewIsCopiedOnWrite)
{
    test::TempDir dir;
    const std::string p = dir.write("w.raw", {1, 2, 3});
    RawGrid g = readRawFile(p, {{3, 1, 1}, VoxelType::UInt8, false, 0});
    ASSERT_TRUE(g.data.isView());
    g.data.data()[0] = std::byte{9};
    EXPECT_FALSE(g.data.isView());
    EXPECT_EQ(g.at(0), 9.0);
    EXPECT_EQ(g.at(2), 3.0);
    EXPECT_EQ(readRawFile(p, {{3, 1, 1}, VoxelType::UInt8, false, 0}).at(0), 1.0);  // the file is untouched
}

TEST(MappedFile, NrrdRawIsMappedGzipIsNot)
{
    test::TempDir dir;
    const std::vector<unsigned char> data{1, 0, 2, 0, 3, 0, 4, 0};
    std::string header = "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 2 2 1\nendian: little\nencoding: raw\n\n";
    std::vector<unsigned char> file(header.begin(), header.end());
    file.insert(file.end(), data.begin(), data.end());
    const std::string p = dir.write("a.nrrd", file);
    const NrrdVolume mapped = readNrrd(p), read = readNrrd(p, FileAccess::Read);
    EXPECT_TRUE(mapped.grid.data.isView());
    EXPECT_FALSE(read.grid.data.isView());
    EXPECT_TRUE(mapped.grid.data == read.grid.data);
    EXPECT_EQ(mapped.grid.at(3), 4.0);
    std::string big = "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 2 2 1\nendian: big\nencoding: raw\n\n";
    std::vector<unsigned char> bfile(big.begin(), big.end());
    bfile.insert(bfile.end(), data.begin(), data.end());
    const NrrdVolume b = readNrrd(dir.write("b.nrrd", bfile));
    EXPECT_FALSE(b.grid.data.isView());
    EXPECT_EQ(b.grid.at(0), 256.0);
}

TEST(MappedFile, MappedAndReadFilesRenderTheSameImage)
{
    test::TempDir dir;
    const std::array<int64_t, 3> dims{21, 17, 19};
    for (const VoxelType type : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32}) {
        std::vector<unsigned char> bytes = randomBytes(size_t(dims[0] * dims[1] * dims[2]) * voxelTypeSize(type), 5);
        if (type == VoxelType::Float32)  // finite floats in [0, 1)
            for (size_t i = 0; i < bytes.size(); i += 4) {
                const float v = float(bytes[i]) / 256.0f;
                std::memcpy(bytes.data() + i, &v, 4);
            }
        const std::string p = dir.write(std::string("r_") + voxelTypeName(type) + ".raw", bytes);
        for (const bool gradients : {false, true}) {
            std::vector<std::vector<float>> images;
            for (const FileAccess access : {FileAccess::Map, FileAccess::Read}) {
                auto raw = std::make_shared<const RawGrid>(readRawFile(p, {dims, type, false, 0}, access));
                Volume vol;
                vol.dense = std::make_shared<DenseField>(raw, std::nullopt);
                RenderSettings s = test::axisSettings(gradients ? Mode::Mgmp : Mode::Mip);
                s.camera.type = CameraSettings::Type::Orbit;
                s.camera.azimuth = 30, s.camera.elevation = 20;
                s.camera.width = s.camera.height = 24;
                images.push_back(render(vol, s).image.pixels);
            }
            EXPECT_EQ(images[0], images[1]) << voxelTypeName(type);
        }
    }
}

}  // namespace
}  // namespace ibatm
