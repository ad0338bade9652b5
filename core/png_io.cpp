#include "core/png_io.h"

#include "core/errors.h"
#include "core/tonemap.h"

#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>

namespace ibatm {

namespace {

constexpr int kZlibLevel = 1;
constexpr int kRowFilter = PNG_FILTER_UP;

/// libpng reports errors by longjmp; the message is kept here for the IoError.
struct PngStatus {
    char message[256] = "";
};

void onPngError(png_structp png, png_const_charp message)
{
    auto* status = static_cast<PngStatus*>(png_get_error_ptr(png));
    std::snprintf(status->message, sizeof(status->message), "%s", message);
    png_longjmp(png, 1);
}

void onPngWarning(png_structp, png_const_charp) {}

void appendBytes(png_structp png, png_bytep data, png_size_t n)
{
    auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
    out->insert(out->end(), data, data + n);
}

void flushNothing(png_structp) {}

/// libpng's structures, destroyed on every path (longjmp only unwinds libpng's frames
/// up to the setjmp in writePngRows / readPngRows, never these owners' frames).
struct PngWriter {
    png_structp png = nullptr;
    png_infop info = nullptr;
    explicit PngWriter(PngStatus* status)
        : png(png_create_write_struct(PNG_LIBPNG_VER_STRING, status, onPngError, onPngWarning)),
          info(png ? png_create_info_struct(png) : nullptr)
    {
    }
    ~PngWriter() { png_destroy_write_struct(&png, &info); }
    PngWriter(const PngWriter&) = delete;
    PngWriter& operator=(const PngWriter&) = delete;
};

struct PngReader {
    png_structp png = nullptr;
    png_infop info = nullptr;
    explicit PngReader(PngStatus* status)
        : png(png_create_read_struct(PNG_LIBPNG_VER_STRING, status, onPngError, onPngWarning)),
          info(png ? png_create_info_struct(png) : nullptr)
    {
    }
    ~PngReader() { png_destroy_read_struct(&png, &info, nullptr); }
    PngReader(const PngReader&) = delete;
    PngReader& operator=(const PngReader&) = delete;
};

/// The libpng calls of a write, apart from every C++ object: longjmp leaves no
/// destructor unrun. @return false with @a status filled on failure.
bool writePngRows(png_structp png, png_infop info, const std::uint8_t* bytes, int width, int height,
                  int channels, std::vector<unsigned char>* out)
{
    if (setjmp(png_jmpbuf(png))) return false;
    static const int kColourType[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                      PNG_COLOR_TYPE_RGB_ALPHA};
    png_set_write_fn(png, out, appendBytes, flushNothing);
    png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, kColourType[channels - 1],
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, kZlibLevel);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, kRowFilter);
    png_write_info(png, info);
    const std::size_t stride = std::size_t(width) * std::size_t(channels);
    for (int y = 0; y < height; ++y) png_write_row(png, bytes + std::size_t(y) * stride);
    png_write_end(png, info);
    return true;
}

/// What a read gives: the samples after libpng's expansions, 8 or 16 bits each.
struct PngRead {
    png_uint_32 width = 0, height = 0;
    int channels = 0, bitDepth = 0;
    std::vector<unsigned char> bytes;
};

/// The libpng calls of a read, apart from every C++ object but @a read's buffer, which
/// is sized once the header is known. @return false with the status filled on failure.
bool readPngRows(png_structp png, png_infop info, std::FILE* file, PngRead* read)
{
    if (setjmp(png_jmpbuf(png))) return false;
    png_init_io(png, file);
    png_read_info(png, info);
    int bitDepth = 0, colourType = 0;
    png_get_IHDR(png, info, &read->width, &read->height, &bitDepth, &colourType, nullptr, nullptr, nullptr);
    if (colourType == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (colourType == PNG_COLOR_TYPE_GRAY && bitDepth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
    if (bitDepth == 16) png_set_swap(png);  // host order (little-endian x86)
    const int passes = png_set_interlace_handling(png);
    png_read_update_info(png, info);
    read->channels = png_get_channels(png, info);
    read->bitDepth = png_get_bit_depth(png, info);
    const std::size_t rowBytes = png_get_rowbytes(png, info);
    if (read->width == 0 || read->height == 0 || rowBytes == 0) png_error(png, "empty image");
    if (std::size_t(read->height) > (std::size_t(1) << 31) / rowBytes) png_error(png, "image too large");
    read->bytes.resize(rowBytes * read->height);
    for (int pass = 0; pass < passes; ++pass)
        for (png_uint_32 y = 0; y < read->height; ++y) png_read_row(png, read->bytes.data() + y * rowBytes, nullptr);
    png_read_end(png, nullptr);
    return true;
}

}  // namespace

std::vector<unsigned char> encodePng(const Image& img, const std::string& path)
{
    if (img.channels < 1 || img.channels > 4)
        throw IoError(path, "PNG holds 1 to 4 channels, image has " + std::to_string(img.channels));
    std::vector<std::uint8_t> bytes(img.pixels.size());
    std::transform(img.pixels.begin(), img.pixels.end(), bytes.begin(), displayByte);
    std::vector<unsigned char> out;
    out.reserve(bytes.size() / 2 + 1024);

    PngStatus status;
    PngWriter writer(&status);
    if (!writer.info || !writePngRows(writer.png, writer.info, bytes.data(), img.width, img.height, img.channels, &out))
        throw IoError(path, std::string("cannot encode PNG: ") + (status.message[0] ? status.message : "out of memory"));
    return out;
}

bool hasPngSignature(const unsigned char* bytes, std::size_t n) { return n >= 8 && png_sig_cmp(bytes, 0, 8) == 0; }

Image decodePng(const std::string& path)
{
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), std::fclose);
    if (!file) throw IoError(path, std::string("cannot read image: ") + std::strerror(errno));
    PngStatus status;
    PngReader reader(&status);
    PngRead read;
    if (!reader.info || !readPngRows(reader.png, reader.info, file.get(), &read))
        throw IoError(path, std::string("cannot read PNG: ") + (status.message[0] ? status.message : "out of memory"));

    // v · (1/max) in float, as OpenImageIO converts: the same bits as ibatm read before.
    Image img(int(read.width), int(read.height), read.channels);
    if (read.bitDepth == 16) {
        for (std::size_t i = 0; i < img.pixels.size(); ++i) {
            std::uint16_t v = 0;
            std::memcpy(&v, read.bytes.data() + 2 * i, 2);
            img.pixels[i] = float(v) * (1.0f / 65535.0f);
        }
    } else {
        for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = float(read.bytes[i]) * (1.0f / 255.0f);
    }
    return img;
}

}  // namespace ibatm
