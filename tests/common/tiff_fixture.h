/// @file tiff_fixture.h
/// @brief An uncompressed 8-bit RGB TIFF written byte by byte (little-endian baseline
///        TIFF), for tests of reading a format that ibatm does not read itself.
#pragma once

#include <fstream>
#include <string>
#include <vector>

namespace ibatm::test {

inline void writeTiff(const std::string& path, int width, int height, const std::vector<unsigned char>& rgb)
{
    std::string b("II*\0", 4);
    auto u16 = [&b](unsigned v) { b.push_back(char(v & 0xff)), b.push_back(char(v >> 8)); };
    auto u32 = [&u16](unsigned v) { u16(v & 0xffff), u16(v >> 16); };
    const unsigned entries = 10, ifd = 8, bits = ifd + 2 + entries * 12 + 4, pixels = bits + 6;
    u32(ifd);
    u16(entries);
    auto entry = [&](unsigned tag, unsigned type, unsigned count, unsigned value) {
        u16(tag), u16(type), u32(count);
        if (type == 3 && count == 1) u16(value), u16(0);
        else u32(value);
    };
    entry(256, 4, 1, unsigned(width));       // ImageWidth
    entry(257, 4, 1, unsigned(height));      // ImageLength
    entry(258, 3, 3, bits);                  // BitsPerSample: 8, 8, 8 (stored at `bits`)
    entry(259, 3, 1, 1);                     // Compression: none
    entry(262, 3, 1, 2);                     // PhotometricInterpretation: RGB
    entry(273, 4, 1, pixels);                // StripOffsets
    entry(277, 3, 1, 3);                     // SamplesPerPixel
    entry(278, 4, 1, unsigned(height));      // RowsPerStrip
    entry(279, 4, 1, unsigned(rgb.size()));  // StripByteCounts
    entry(284, 3, 1, 1);                     // PlanarConfiguration: chunky
    u32(0);                                  // no next IFD
    u16(8), u16(8), u16(8);
    b.append(rgb.begin(), rgb.end());
    std::ofstream(path, std::ios::binary) << b;
}

}  // namespace ibatm::test
