// Reading what other programs write: PNG variants that ibatm itself never writes
// (16 bits, palettes with transparency, grey below 8 bits, interlacing) through libpng,
// and formats other than EXR/PNG through the OpenImageIO module loaded on demand
// (core/oiio_on_demand.h, core/module_loader.h).
#include "core/errors.h"
#include "core/image_io.h"
#include "core/module_loader.h"
#include "core/oiio_on_demand.h"
#include "common/tiff_fixture.h"

#include <gtest/gtest.h>
#include <png.h>

#include <unistd.h>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace ibatm;

namespace {

fs::path scratch(const std::string& name)
{
    const fs::path dir = fs::temp_directory_path() / ("ibatm_read_formats_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return dir / name;
}

/// Writes a PNG with libpng's defaults; @a rows are the raw bytes of each row as the
/// format stores them (big-endian for 16 bits).
void writePng(const fs::path& path, int width, int height, int bitDepth, int colourType,
              const std::vector<std::vector<unsigned char>>& rows, const std::vector<png_color>& palette = {},
              const std::vector<unsigned char>& transparency = {}, bool interlaced = false)
{
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        std::fclose(f);
        FAIL() << "libpng failed to write the fixture";
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), bitDepth, colourType,
                 interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    if (!palette.empty()) png_set_PLTE(png, info, palette.data(), int(palette.size()));
    if (!transparency.empty())
        png_set_tRNS(png, info, transparency.data(), int(transparency.size()), nullptr);
    png_write_info(png, info);
    std::vector<png_bytep> pointers;
    for (const auto& r : rows) pointers.push_back(const_cast<png_bytep>(r.data()));
    png_write_image(png, pointers.data());
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
}

}  // namespace

TEST(ImageReadFormats, SixteenBitGreyIsValueOver65535)
{
    const fs::path path = scratch("grey16.png");
    const std::vector<unsigned> values = {0, 1, 256, 32768, 65534, 65535};
    std::vector<unsigned char> row;
    for (unsigned v : values) row.push_back((unsigned char)(v >> 8)), row.push_back((unsigned char)(v & 0xff));
    writePng(path, int(values.size()), 1, 16, PNG_COLOR_TYPE_GRAY, {row});
    const Image img = readImage(path.string());
    ASSERT_EQ(img.channels, 1);
    ASSERT_EQ(img.width, int(values.size()));
    for (std::size_t i = 0; i < values.size(); ++i) EXPECT_EQ(img.pixels[i], float(values[i]) * (1.0f / 65535.0f)) << i;
}

TEST(ImageReadFormats, PaletteWithTransparencyBecomesRgba)
{
    const fs::path path = scratch("palette.png");
    const std::vector<png_color> palette = {{255, 0, 0}, {0, 128, 255}, {10, 20, 30}};
    writePng(path, 3, 1, 8, PNG_COLOR_TYPE_PALETTE, {{2, 0, 1}}, palette, {255, 0, 100});
    const Image img = readImage(path.string());
    ASSERT_EQ(img.channels, 4);
    constexpr float k = 1.0f / 255.0f;
    const std::vector<float> expected = {10 * k, 20 * k, 30 * k, 100 * k, 1, 0, 0, 1, 0, 128 * k, 1, 0};
    EXPECT_EQ(img.pixels, expected);
}

TEST(ImageReadFormats, OneBitGreyAndInterlacedRowsExpandToEightBits)
{
    const fs::path bw = scratch("bw.png");
    writePng(bw, 8, 1, 1, PNG_COLOR_TYPE_GRAY, {{0b10110000}});
    const Image a = readImage(bw.string());
    EXPECT_EQ(a.pixels, (std::vector<float>{1, 0, 1, 1, 0, 0, 0, 0}));

    const fs::path inter = scratch("interlaced.png");
    std::vector<std::vector<unsigned char>> rows;
    for (int y = 0; y < 9; ++y) {
        rows.emplace_back();
        for (int x = 0; x < 11; ++x) rows.back().push_back((unsigned char)(y * 11 + x));
    }
    writePng(inter, 11, 9, 8, PNG_COLOR_TYPE_GRAY, rows, {}, {}, true);
    const Image b = readImage(inter.string());
    ASSERT_EQ(b.width, 11);
    for (int y = 0; y < 9; ++y)
        for (int x = 0; x < 11; ++x) EXPECT_EQ(b.at(x, y, 0), float(y * 11 + x) * (1.0f / 255.0f)) << x << "," << y;
}

TEST(ImageReadFormats, TiffIsReadThroughTheOpenImageIoModule)
{
    const fs::path path = scratch("rgb.tif");
    std::vector<unsigned char> rgb;
    for (int i = 0; i < 5 * 3 * 3; ++i) rgb.push_back((unsigned char)(i * 5));
    test::writeTiff(path.string(), 5, 3, rgb);
    const Image img = readImage(path.string());
    ASSERT_EQ(img.width, 5);
    ASSERT_EQ(img.height, 3);
    ASSERT_EQ(img.channels, 3);
    for (std::size_t i = 0; i < rgb.size(); ++i) EXPECT_EQ(img.pixels[i], float(rgb[i]) * (1.0f / 255.0f)) << i;

    std::ofstream(scratch("garbage.tif")) << "not a tiff at all";
    EXPECT_THROW(readImage(scratch("garbage.tif").string()), IoError);
}

TEST(ImageReadFormats, NativeReadersGiveOpenImageIosBits)
{
    // What readImage gave when every format went through OpenImageIO.
    std::vector<std::vector<unsigned char>> rows8(1), rows16(1);
    for (int v = 0; v < 256; ++v) rows8[0].push_back((unsigned char)v);
    for (int v = 0; v < 256; ++v) rows16[0].push_back((unsigned char)v), rows16[0].push_back((unsigned char)(v * 7));
    writePng(scratch("all8.png"), 256, 1, 8, PNG_COLOR_TYPE_GRAY, rows8);
    writePng(scratch("all16.png"), 256, 1, 16, PNG_COLOR_TYPE_GRAY, rows16);
    Image hdr(31, 4, 4);
    for (std::size_t i = 0; i < hdr.pixels.size(); ++i) hdr.pixels[i] = float(i) * 0.37f - 20.0f;
    writeImageAtomic(hdr, scratch("rgba.exr").string());
    for (const char* name : {"all8.png", "all16.png", "rgba.exr"}) {
        const Image native = readImage(scratch(name).string());
        const Image oiio = readImageWithOiio(scratch(name).string());
        ASSERT_EQ(native.channels, oiio.channels) << name;
        EXPECT_EQ(native.pixels, oiio.pixels) << name;
    }
}

TEST(ImageReadFormats, AMissingModuleIsAClearErrorNamingItAndTheFolders)
{
    try {
        moduleSymbol("libibatm_no_such_module.so", "entry", "testing");
        FAIL() << "expected Error";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("testing needs the module libibatm_no_such_module.so"), std::string::npos) << what;
        for (const std::string& folder : moduleFolders()) EXPECT_NE(what.find(folder), std::string::npos) << what;
    }
    EXPECT_THROW(moduleSymbol("libibatm_oiio.so", "no_such_symbol", "testing"), Error);
}
