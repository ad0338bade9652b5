#include "core/exr_io.h"

#include "core/errors.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfThreading.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <exception>
#include <thread>

namespace ibatm {

namespace {

/// An Imf::OStream into memory: OpenEXR seeks back to write the offset table.
class MemoryStream : public Imf::OStream {
public:
    MemoryStream() : Imf::OStream("memory") {}
    void write(const char c[], int n) override
    {
        const std::size_t end = mPos + std::size_t(n);
        if (end > mBytes.size()) mBytes.resize(end);
        std::memcpy(mBytes.data() + mPos, c, std::size_t(n));
        mPos = end;
    }
    uint64_t tellp() override { return mPos; }
    void seekp(uint64_t pos) override { mPos = pos; }
    std::vector<char> take() { return std::move(mBytes); }

private:
    std::vector<char> mBytes;
    std::size_t mPos = 0;
};

std::string channelName(int channels, int c)
{
    static const char* const kGrey[] = {"Y", "A"};
    static const char* const kColour[] = {"R", "G", "B", "A"};
    if (channels <= 2) return kGrey[c];
    if (c < 4) return kColour[c];
    return "channel" + std::to_string(c);
}

/// OpenEXR compresses blocks of 16 scan lines in parallel with its own thread pool;
/// set up once, as large as the machine.
int exrThreads()
{
    static const int threads = [] {
        const int n = int(std::max(1u, std::thread::hardware_concurrency()));
        Imf::setGlobalThreadCount(n);
        return n;
    }();
    return threads;
}

}  // namespace

std::vector<char> encodeExr(const Image& img, const std::string& path)
{
    try {
        Imf::Header header(img.width, img.height);
        header.compression() = Imf::ZIP_COMPRESSION;
        // zlib's fastest level: a third less time than OpenEXR's default (4) for 1 % more
        // bytes on renders (results/startup/README.md).
        header.zipCompressionLevel() = 1;
        Imf::FrameBuffer frame;
        const std::size_t xStride = sizeof(float) * std::size_t(img.channels);
        std::vector<std::string> names;
        for (int c = 0; c < img.channels; ++c) {
            names.push_back(channelName(img.channels, c));
            header.channels().insert(names.back(), Imf::Channel(Imf::FLOAT));
            frame.insert(names.back(), Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(
                                                                   img.pixels.data() + c)),
                                                  xStride, xStride * std::size_t(img.width)));
        }
        MemoryStream stream;
        {
            Imf::OutputFile file(stream, header, exrThreads());
            file.setFrameBuffer(frame);
            file.writePixels(img.height);
        }  // the destructor writes the offset table
        return stream.take();
    } catch (const std::exception& e) {
        throw IoError(path, std::string("cannot encode EXR: ") + e.what());
    }
}

bool hasExrSignature(const unsigned char* bytes, std::size_t n)
{
    static constexpr std::array<unsigned char, 4> kMagic = {0x76, 0x2f, 0x31, 0x01};
    return n >= kMagic.size() && std::equal(kMagic.begin(), kMagic.end(), bytes);
}

Image decodeExr(const std::string& path)
{
    try {
        Imf::InputFile file(path.c_str(), exrThreads());
        const Imf::Header& header = file.header();
        const Imath::Box2i window = header.dataWindow();
        const long width = long(window.max.x) - window.min.x + 1;
        const long height = long(window.max.y) - window.min.y + 1;
        std::vector<std::string> names;
        for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
            if (it.channel().xSampling != 1 || it.channel().ySampling != 1)
                throw IoError(path, std::string("cannot read EXR: channel ") + it.name() + " is subsampled");
            names.push_back(it.name());
        }
        if (width <= 0 || height <= 0 || names.empty() || width * height > (1L << 31))
            throw IoError(path, "cannot read EXR: not an image with at least one channel");
        // Colour channels first, as image files name them, then the rest in file order.
        static const char* const kFirst[] = {"R", "G", "B", "Y", "A"};
        std::vector<std::string> order;
        for (const char* n : kFirst)
            if (std::find(names.begin(), names.end(), n) != names.end()) order.push_back(n);
        for (const std::string& n : names)
            if (std::find(order.begin(), order.end(), n) == order.end()) order.push_back(n);

        Image img(int(width), int(height), int(order.size()));
        Imf::FrameBuffer frame;
        const std::size_t xStride = sizeof(float) * order.size();
        for (std::size_t c = 0; c < order.size(); ++c)
            frame.insert(order[c], Imf::Slice::Make(Imf::FLOAT, img.pixels.data() + c, window, xStride,
                                                    xStride * std::size_t(width)));
        file.setFrameBuffer(frame);
        file.readPixels(window.min.y, window.max.y);
        return img;
    } catch (const IoError&) {
        throw;
    } catch (const std::exception& e) {
        throw IoError(path, std::string("cannot read EXR: ") + e.what());
    }
}

}  // namespace ibatm
