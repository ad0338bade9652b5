// Tests of core/image_io.h: EXR/PNG round trips, the atomic write, and checkWritable.
#include "core/image_io.h"
#include "core/errors.h"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <random>
#include <string>

namespace fs = std::filesystem;
using namespace ibatm;

namespace {

constexpr float kPngTolerance = 0.5f / 255.0f + 1e-6f;  // rounding to 8 bits

/// A fresh, empty folder per test, removed afterwards.
class ImageIoTest : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() /
               ("ibatm_image_io_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override
    {
        fs::permissions(mDir, fs::perms::owner_all, fs::perm_options::add);
        fs::remove_all(mDir);
    }
    std::string file(const std::string& name) const { return (mDir / name).string(); }
    std::vector<std::string> entries() const
    {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(mDir))
            names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }

    fs::path mDir;
};

Image randomImage(int w, int h, int c, float lo, float hi, unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> dist(lo, hi);
    Image img(w, h, c);
    for (float& v : img.pixels) v = dist(rng);
    return img;
}

}  // namespace

TEST_F(ImageIoTest, ExrRoundTripIsExactForEveryChannelCount)
{
    for (int channels : {1, 3, 4}) {
        // Negative, tiny and large values: half floats would lose them.
        Image img = randomImage(17, 9, channels, -3.0f, 1000.0f, 7u + channels);
        img.at(0, 0, 0) = 1e-30f;
        img.at(1, 0, 0) = 65504.0f * 4.0f;
        const std::string path = file("rt" + std::to_string(channels) + ".exr");
        writeImageAtomic(img, path);
        const Image back = readImage(path);
        ASSERT_EQ(back.width, 17);
        ASSERT_EQ(back.height, 9);
        ASSERT_EQ(back.channels, channels);
        EXPECT_EQ(back.pixels, img.pixels) << channels << " channels";
    }
}

TEST_F(ImageIoTest, ExrRowZeroIsTheTopRow)
{
    Image img(2, 3, 1);
    for (int y = 0; y < 3; ++y) img.at(0, y, 0) = static_cast<float>(y);
    writeImageAtomic(img, file("rows.exr"));
    const Image back = readImage(file("rows.exr"));
    EXPECT_EQ(back.at(0, 0, 0), 0.0f);
    EXPECT_EQ(back.at(0, 2, 0), 2.0f);
}

TEST_F(ImageIoTest, PngRoundTripWithinHalfAStep)
{
    for (int channels : {1, 3, 4}) {
        const Image img = randomImage(13, 11, channels, 0.0f, 1.0f, 11u + channels);
        const std::string path = file("rt" + std::to_string(channels) + ".png");
        writeImageAtomic(img, path);
        const Image back = readImage(path);
        ASSERT_EQ(back.channels, channels);
        for (std::size_t i = 0; i < img.pixels.size(); ++i) {
            ASSERT_NEAR(back.pixels[i], img.pixels[i], kPngTolerance) << "sample " << i;
        }
    }
}

TEST_F(ImageIoTest, PngKeepsColourUnderZeroAlpha)
{
    // OIIO would premultiply on read or divide on write unless told the alpha is
    // unassociated; either would change these colours.
    Image img(1, 1, 4);
    img.pixels = {0.8f, 0.4f, 0.2f, 0.0f};
    writeImageAtomic(img, file("alpha.png"));
    const Image back = readImage(file("alpha.png"));
    EXPECT_NEAR(back.pixels[0], 0.8f, kPngTolerance);
    EXPECT_NEAR(back.pixels[1], 0.4f, kPngTolerance);
    EXPECT_NEAR(back.pixels[2], 0.2f, kPngTolerance);
    EXPECT_EQ(back.pixels[3], 0.0f);
}

TEST_F(ImageIoTest, PngRoundsToNearestAndClamps)
{
    Image img(6, 1, 1);
    img.pixels = {-0.5f,
                  2.0f,
                  0.5f / 255.0f + 1e-4f,
                  0.5f / 255.0f - 1e-4f,
                  100.6f / 255.0f,
                  std::numeric_limits<float>::quiet_NaN()};
    writeImageAtomic(img, file("round.png"));
    const Image back = readImage(file("round.png"));
    const std::vector<float> expected = {0.0f, 1.0f, 1.0f / 255.0f, 0.0f, 101.0f / 255.0f,
                                         0.0f};
    for (std::size_t i = 0; i < expected.size(); ++i)
        EXPECT_FLOAT_EQ(back.pixels[i], expected[i]) << i;
}

TEST_F(ImageIoTest, SuccessfulWriteLeavesOnlyTheTarget)
{
    writeImageAtomic(randomImage(4, 4, 3, 0, 1, 1), file("out.exr"));
    writeImageAtomic(randomImage(4, 4, 3, 0, 1, 2), file("out.png"));
    EXPECT_EQ(entries(), (std::vector<std::string>{"out.exr", "out.png"}));
}

TEST_F(ImageIoTest, OverwriteReplacesTheOldFile)
{
    writeImageAtomic(Image(3, 2, 1, 0.25f), file("out.exr"));
    writeImageAtomic(Image(5, 4, 1, 0.75f), file("out.exr"));
    const Image back = readImage(file("out.exr"));
    EXPECT_EQ(back.width, 5);
    EXPECT_EQ(back.pixels.front(), 0.75f);
    EXPECT_EQ(entries(), std::vector<std::string>{"out.exr"});
}

TEST_F(ImageIoTest, MissingFolderIsAnIoErrorNamingThePathAndWritesNothing)
{
    const std::string path = file("no/such/folder/out.exr");
    try {
        writeImageAtomic(Image(2, 2, 3), path);
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        EXPECT_EQ(e.path(), path);
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        EXPECT_EQ(e.exitCode(), kExitIo);
    }
    EXPECT_TRUE(entries().empty());
}

TEST_F(ImageIoTest, FolderThatIsAFileIsAnIoError)
{
    std::ofstream(file("plain")) << "x";
    EXPECT_THROW(writeImageAtomic(Image(2, 2, 3), file("plain/out.png")), IoError);
    EXPECT_THROW(checkWritable(file("plain/out.png")), IoError);
    EXPECT_EQ(entries(), std::vector<std::string>{"plain"});
}

TEST_F(ImageIoTest, ReadOnlyFolderIsAnIoErrorAndLeavesNoFile)
{
    if (::geteuid() == 0) GTEST_SKIP() << "root ignores folder permissions";
    const fs::path ro = mDir / "ro";
    fs::create_directory(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    const std::string path = (ro / "out.exr").string();
    EXPECT_THROW(checkWritable(path), IoError);
    EXPECT_THROW(writeImageAtomic(Image(2, 2, 3), path), IoError);
    fs::permissions(ro, fs::perms::owner_all);
    EXPECT_TRUE(fs::is_empty(ro));
}

TEST_F(ImageIoTest, UnsupportedExtensionIsAnIoError)
{
    EXPECT_THROW(writeImageAtomic(Image(2, 2, 3), file("out.tif")), IoError);
    EXPECT_THROW(checkWritable(file("out.jpeg")), IoError);
    EXPECT_TRUE(entries().empty());
}

TEST_F(ImageIoTest, CheckWritableAcceptsAWritableFolderAndLeavesNoProbe)
{
    EXPECT_EQ(checkWritable(file("out.EXR")), mDir.string());
    EXPECT_TRUE(entries().empty());
    EXPECT_THROW(checkWritable(file("missing/out.png")), IoError);
    fs::create_directory(mDir / "dir.png");
    EXPECT_THROW(checkWritable(file("dir.png")), IoError);
}

TEST_F(ImageIoTest, UnreadableFileIsAnIoErrorNamingIt)
{
    const std::string missing = file("missing.exr");
    try {
        readImage(missing);
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        EXPECT_EQ(e.path(), missing);
    }
    std::ofstream(file("garbage.png")) << "not a png";
    EXPECT_THROW(readImage(file("garbage.png")), IoError);
}

// --- the file formats themselves (core/exr_io.h, core/png_io.h) -------------------------

namespace {

std::string readBytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

template <typename T>
T readLittle(const std::string& bytes, std::size_t at)
{
    T v{};
    std::memcpy(&v, bytes.data() + at, sizeof(T));
    return v;
}

/// The attributes of an EXR header, parsed from the bytes (independent of OpenEXR):
/// name -> (type, value bytes).
std::map<std::string, std::pair<std::string, std::string>> exrAttributes(const std::string& bytes)
{
    std::map<std::string, std::pair<std::string, std::string>> attrs;
    std::size_t at = 8;  // magic and version
    for (;;) {
        const std::string name = bytes.c_str() + at;
        at += name.size() + 1;
        if (name.empty()) break;
        const std::string type = bytes.c_str() + at;
        at += type.size() + 1;
        const auto size = readLittle<std::int32_t>(bytes, at);
        attrs[name] = {type, bytes.substr(at + 4, std::size_t(size))};
        at += 4 + std::size_t(size);
    }
    return attrs;
}

/// The channels of an EXR chlist attribute: name -> pixel type (2 = float).
std::map<std::string, int> exrChannels(const std::string& chlist)
{
    std::map<std::string, int> channels;
    for (std::size_t at = 0; at < chlist.size() && chlist[at] != '\0';) {
        const std::string name = chlist.c_str() + at;
        at += name.size() + 1;
        channels[name] = readLittle<std::int32_t>(chlist, at);
        at += 16;  // type, pLinear + reserved, xSampling, ySampling
    }
    return channels;
}

/// The chunk types of a PNG file in order, and its IHDR's bit depth and colour type.
struct PngChunks {
    std::vector<std::string> types;
    int bitDepth = 0, colourType = 0;
};

PngChunks pngChunks(const std::string& bytes)
{
    PngChunks c;
    for (std::size_t at = 8; at + 8 <= bytes.size();) {
        const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + at);
        const std::size_t n = (std::size_t(b[0]) << 24) | (b[1] << 16) | (b[2] << 8) | b[3];
        c.types.push_back(bytes.substr(at + 4, 4));
        if (c.types.back() == "IHDR") {
            c.bitDepth = b[16];
            c.colourType = b[17];
        }
        at += 12 + n;
    }
    return c;
}

}  // namespace

TEST_F(ImageIoTest, ExrKeepsEveryFloatBitPatternIncludingNanAndDenormals)
{
    std::mt19937 rng(2024);
    for (int channels : {1, 2, 3, 4, 5}) {
        Image img(23, 7, channels);
        for (float& v : img.pixels) {
            const std::uint32_t bits = rng();
            std::memcpy(&v, &bits, sizeof(v));
        }
        const std::uint32_t specials[] = {0x7fc00001u, 0xff800000u, 0x7f800000u, 0x00000001u, 0x80000000u};
        for (std::size_t i = 0; i < std::size(specials); ++i) std::memcpy(&img.pixels[i], &specials[i], 4);
        const std::string path = file("bits" + std::to_string(channels) + ".exr");
        writeImageAtomic(img, path);
        const Image back = readImage(path);
        ASSERT_EQ(back.channels, channels);
        ASSERT_EQ(back.pixels.size(), img.pixels.size());
        EXPECT_EQ(std::memcmp(back.pixels.data(), img.pixels.data(), img.pixels.size() * sizeof(float)), 0)
            << channels << " channels";
    }
}

TEST_F(ImageIoTest, ExrHeaderIsFloatZipScanlinesWithTheChannelNames)
{
    const std::map<int, std::vector<std::string>> names = {
        {1, {"Y"}}, {2, {"A", "Y"}}, {3, {"B", "G", "R"}}, {4, {"A", "B", "G", "R"}},
        {5, {"A", "B", "G", "R", "channel4"}}};
    for (const auto& [channels, expected] : names) {
        const std::string path = file("hdr" + std::to_string(channels) + ".exr");
        writeImageAtomic(randomImage(9, 5, channels, 0, 1, 3), path);
        const std::string bytes = readBytes(path);
        ASSERT_EQ(bytes.substr(0, 4), std::string("\x76\x2f\x31\x01", 4));
        EXPECT_EQ(bytes[4], 2) << "version 2, single-part scan lines (no tiles, no deep data)";
        EXPECT_EQ(bytes[5] & 0x1e, 0) << "no tiles, long names, deep data or multi-part flags";
        auto attrs = exrAttributes(bytes);
        EXPECT_EQ(attrs["compression"].second, std::string(1, '\3')) << "ZIP_COMPRESSION";
        EXPECT_EQ(attrs["lineOrder"].second, std::string(1, '\0')) << "INCREASING_Y";
        const auto window = attrs["dataWindow"].second;
        ASSERT_EQ(window.size(), 16u);
        EXPECT_EQ(readLittle<std::int32_t>(window, 8), 8);   // max x = width - 1
        EXPECT_EQ(readLittle<std::int32_t>(window, 12), 4);  // max y
        EXPECT_EQ(attrs["displayWindow"].second, window);
        const auto chlist = exrChannels(attrs["channels"].second);
        std::vector<std::string> got;
        for (const auto& [name, type] : chlist) {
            got.push_back(name);
            EXPECT_EQ(type, 2) << name << " is FLOAT";
        }
        EXPECT_EQ(got, expected);
        // The standard attributes only, nothing that changes from run to run (no date).
        std::vector<std::string> keys;
        for (const auto& kv : attrs) keys.push_back(kv.first);
        EXPECT_EQ(keys, (std::vector<std::string>{"channels", "compression", "dataWindow", "displayWindow",
                                                  "lineOrder", "pixelAspectRatio", "screenWindowCenter",
                                                  "screenWindowWidth"}));
    }
}

TEST_F(ImageIoTest, ExrFilesOfTheSameImageAreTheSameBytes)
{
    const Image img = randomImage(64, 40, 4, -1, 5, 9);
    writeImageAtomic(img, file("a.exr"));
    writeImageAtomic(img, file("b.exr"));
    EXPECT_EQ(readBytes(file("a.exr")), readBytes(file("b.exr")));
}

TEST_F(ImageIoTest, PngEightBitValuesComeBackExactly)
{
    for (int channels : {1, 2, 3, 4}) {
        Image img(64, 5, channels);
        for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = float((i * 37) % 256) / 255.0f;
        const std::string path = file("exact" + std::to_string(channels) + ".png");
        writeImageAtomic(img, path);
        const Image back = readImage(path);
        ASSERT_EQ(back.channels, channels);
        ASSERT_EQ(back.width, 64);
        for (std::size_t i = 0; i < img.pixels.size(); ++i)
            ASSERT_EQ(back.pixels[i], float((i * 37) % 256) * (1.0f / 255.0f)) << channels << " channels, " << i;

        const PngChunks chunks = pngChunks(readBytes(path));
        static const int kColourType[] = {0, 4, 2, 6};  // grey, grey + alpha, RGB, RGBA
        EXPECT_EQ(chunks.bitDepth, 8);
        EXPECT_EQ(chunks.colourType, kColourType[channels - 1]);
        // Values as they are: no gamma, sRGB or colour-profile chunk for a reader to apply.
        ASSERT_FALSE(chunks.types.empty());
        EXPECT_EQ(chunks.types.front(), "IHDR");
        EXPECT_EQ(chunks.types.back(), "IEND");
        for (const std::string& t : chunks.types) EXPECT_TRUE(t == "IHDR" || t == "IDAT" || t == "IEND") << t;
    }
}

TEST_F(ImageIoTest, PngHoldsAtMostFourChannels)
{
    EXPECT_THROW(writeImageAtomic(Image(2, 2, 5), file("five.png")), IoError);
    EXPECT_TRUE(entries().empty());
}

TEST_F(ImageIoTest, FilesAreReadByContentAndAnExrOrPngNameMustHoldThatFormat)
{
    writeImageAtomic(Image(2, 2, 3, 0.5f), file("real.png"));
    fs::copy_file(file("real.png"), file("real.image"));
    EXPECT_EQ(readImage(file("real.image")).pixels, readImage(file("real.png")).pixels);
    std::ofstream(file("text.exr")) << "not an image";
    try {
        readImage(file("text.exr"));
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("not an EXR file"), std::string::npos) << e.what();
    }
}
