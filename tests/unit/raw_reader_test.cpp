// Tests for core/raw_reader.h and the voxel type table of core/raw_grid.h.
#include "core/errors.h"
#include "core/raw_reader.h"

#include "tests/unit/volume_test_util.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstring>
#include <limits>
#include <random>

namespace ibatm {
namespace {

using test::contains;
using test::encode;

class RawReaderTest : public ::testing::Test {
protected:
    std::string write(const std::string& name, const std::vector<unsigned char>& bytes)
    {
        return mDir.write(name, bytes);
    }
    test::TempDir mDir;
};

TEST_F(RawReaderTest, EveryTypeAndByteOrderReadsBackExactly)
{
    const std::array<int64_t, 3> dims{3, 2, 2};  // 12 voxels
    const std::vector<uint8_t> u8{0, 1, 2, 127, 128, 200, 254, 255, 3, 4, 5, 6};
    const std::vector<uint16_t> u16{0, 1, 255, 256, 1000, 32767, 32768, 65534, 65535, 7, 8, 4660};
    const std::vector<int16_t> i16{-32768, -1, 0, 1, 255, 256, -256, 32767, 1234, -1234, 7, -7};
    const std::vector<float> f32{0.0f, -0.0f, 1.5f, -2.25f, 3.1415926f, 1e-30f, 1e30f, -7.0f,
                                 std::numeric_limits<float>::infinity(), 0.1f, 0.2f, 65504.0f};
    const std::vector<double> f64{0.0, 1.0 / 3.0, -2.5, 1e-300, 1e300, 42.0, -1e-9, 7.0, 8.0, 9.0, 10.0, 11.0};

    for (const bool big : {false, true}) {
        const std::string order = big ? "big" : "little";
        auto run = [&](VoxelType type, auto values) {
            SCOPED_TRACE(std::string(voxelTypeName(type)) + " " + order);
            const std::string p = write(std::string(voxelTypeName(type)) + order + ".raw", encode(values, big));
            const RawGrid g = readRawFile(p, {dims, type, big, 0});
            EXPECT_EQ(g.type, type);
            EXPECT_EQ(g.dims, dims);
            ASSERT_EQ(g.voxelCount(), values.size());
            for (size_t i = 0; i < values.size(); ++i) EXPECT_EQ(g.at(i), double(values[i])) << "voxel " << i;
        };
        run(VoxelType::UInt8, u8);
        run(VoxelType::UInt16, u16);
        run(VoxelType::Int16, i16);
        run(VoxelType::Float32, f32);
        run(VoxelType::Float64, f64);
    }
}

TEST_F(RawReaderTest, XIsFastestThenYThenZ)
{
    std::vector<uint16_t> v(4 * 3 * 2);
    for (size_t i = 0; i < v.size(); ++i) v[i] = uint16_t(i);
    const RawGrid g = readRawFile(write("order.raw", encode(v, false)), {{4, 3, 2}, VoxelType::UInt16, false, 0});
    EXPECT_EQ(g.at(1, 0, 0), 1.0);
    EXPECT_EQ(g.at(0, 1, 0), 4.0);
    EXPECT_EQ(g.at(0, 0, 1), 12.0);
    EXPECT_EQ(g.at(3, 2, 1), 23.0);
}

TEST_F(RawReaderTest, HeaderBytesAreSkipped)
{
    std::vector<unsigned char> bytes(7, 0xAB);  // a 7-byte header of junk
    const auto data = encode(std::vector<int16_t>{-5, 6}, true);
    bytes.insert(bytes.end(), data.begin(), data.end());
    const RawGrid g = readRawFile(write("header.raw", bytes), {{2, 1, 1}, VoxelType::Int16, true, 7});
    EXPECT_EQ(g.at(0), -5.0);
    EXPECT_EQ(g.at(1), 6.0);
}

template <class F>
std::string ioErrorOf(F f)
{
    return test::messageOf<IoError>(f);
}

TEST_F(RawReaderTest, WrongSizesAreRefusedWithExpectedAndActualBytes)
{
    const RawLayout layout{{4, 4, 4}, VoxelType::UInt16, false, 0};  // 128 bytes
    const std::string truncated = write("short.raw", std::vector<unsigned char>(127));
    std::string msg = ioErrorOf([&] { readRawFile(truncated, layout); });
    EXPECT_TRUE(contains(msg, "short.raw")) << msg;
    EXPECT_TRUE(contains(msg, "truncated")) << msg;
    EXPECT_TRUE(contains(msg, "expected 128 bytes")) << msg;
    EXPECT_TRUE(contains(msg, "found 127")) << msg;

    msg = ioErrorOf([&] { readRawFile(write("long.raw", std::vector<unsigned char>(129)), layout); });
    EXPECT_TRUE(contains(msg, "larger")) << msg;
    EXPECT_TRUE(contains(msg, "found 129")) << msg;

    msg = ioErrorOf([&] { readRawFile(write("empty.raw", {}), layout); });
    EXPECT_TRUE(contains(msg, "empty")) << msg;

    // The header counts too: 128 data bytes but a 4-byte header was announced.
    msg = ioErrorOf([&] { readRawFile(write("nohdr.raw", std::vector<unsigned char>(128)),
                                      {{4, 4, 4}, VoxelType::UInt16, false, 4}); });
    EXPECT_TRUE(contains(msg, "expected 132 bytes")) << msg;
}

TEST_F(RawReaderTest, BadDimsAndMissingFilesAreRefused)
{
    const std::string p = write("one.raw", {1});
    EXPECT_THROW(readRawFile(p, {{0, 1, 1}, VoxelType::UInt8, false, 0}), IoError);
    EXPECT_THROW(readRawFile(p, {{1, -3, 1}, VoxelType::UInt8, false, 0}), IoError);
    // A product that overflows 64 bits must be caught before any allocation.
    const int64_t huge = int64_t(1) << 40;
    const std::string msg = ioErrorOf([&] { readRawFile(p, {{huge, huge, huge}, VoxelType::Float64, false, 0}); });
    EXPECT_TRUE(contains(msg, "exceed")) << msg;
    EXPECT_THROW(readRawFile(mDir.file("absent.raw"), {{1, 1, 1}, VoxelType::UInt8, false, 0}), IoError);
    EXPECT_EQ(readRawFile(p, {{1, 1, 1}, VoxelType::UInt8, false, 0}).at(0), 1.0);
}

TEST_F(RawReaderTest, ChunkedParallelReadsGiveThePlainReadsBytes)
{
    // Odd sizes across the 4 MiB chunks, from odd offsets, on one thread and two.
    std::mt19937 rng(3);
    std::vector<unsigned char> bytes((size_t(4) << 20) * 3 + 12345);
    for (auto& b : bytes) b = static_cast<unsigned char>(rng());
    const std::string p = write("chunks.bin", bytes);
    for (int threads : {1, 2}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
        for (const auto& [offset, size] : {std::pair<uint64_t, uint64_t>{0, bytes.size()}, {7, bytes.size() - 7},
                                           {(uint64_t(4) << 20) - 1, (uint64_t(4) << 20) + 3}, {123, 1}, {5, 0}}) {
            SCOPED_TRACE(std::to_string(offset) + " + " + std::to_string(size));
            std::vector<std::byte> got(size + 1, std::byte{0x5A});
            readFileRange(p, offset, size, got.data());
            ASSERT_EQ(std::memcmp(got.data(), bytes.data() + offset, size_t(size)), 0);
            EXPECT_EQ(got[size], std::byte{0x5A});  // nothing past the range
        }
    }
    std::vector<std::byte> got(100);
    const std::string msg = ioErrorOf([&] { readFileRange(p, bytes.size() - 50, 100, got.data()); });
    EXPECT_TRUE(contains(msg, "chunks.bin")) << msg;
    EXPECT_TRUE(contains(msg, "ends at byte")) << msg;
    EXPECT_THROW(readFileRange(mDir.file("absent.bin"), 0, 1, got.data()), IoError);
}

TEST_F(RawReaderTest, ALargeBigEndianFileReadsBackExactly)
{
    // Several chunks of uint16 after a header, swapped to host order, with zero slack.
    const std::array<int64_t, 3> dims{257, 129, 131};
    std::vector<uint16_t> v(size_t(dims[0] * dims[1] * dims[2]));
    std::mt19937 rng(8);
    for (auto& x : v) x = uint16_t(rng());
    std::vector<unsigned char> bytes(6, 0xCD);
    const auto data = encode(v, true);
    bytes.insert(bytes.end(), data.begin(), data.end());
    const RawGrid g = readRawFile(write("big.raw", bytes), {dims, VoxelType::UInt16, true, 6}, FileAccess::Read);
    ASSERT_FALSE(g.data.isView());
    for (size_t i = 0; i < v.size(); ++i) ASSERT_EQ(g.at(i), double(v[i])) << "voxel " << i;
    for (size_t i = 0; i < VoxelBytes::kSlack; ++i) EXPECT_EQ(g.data.data()[g.data.size() + i], std::byte{0});
}

TEST(VoxelTypeTest, NamesSizesAndParsingAgree)
{
    const auto names = voxelTypeNames();
    ASSERT_EQ(names.size(), 5u);
    const size_t sizes[] = {1, 2, 2, 4, 8};
    for (size_t i = 0; i < names.size(); ++i) {
        VoxelType t{};
        ASSERT_TRUE(parseVoxelType(names[i], t)) << names[i];
        EXPECT_EQ(voxelTypeName(t), names[i]);
        EXPECT_EQ(voxelTypeSize(t), sizes[i]);
    }
    VoxelType t{};
    EXPECT_FALSE(parseVoxelType("float16", t));
    EXPECT_FALSE(parseVoxelType("uchar", t));  // a NRRD spelling, not a config name
}

}  // namespace
}  // namespace ibatm
