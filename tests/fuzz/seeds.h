/// @file seeds.h
/// @brief The raw and NRRD fuzz targets' seed inputs, built in code (no volume files in
/// the tree): one small valid input per voxel type, byte order, encoding and header
/// feature the readers handle. scripts/fuzz.sh writes them as the starting corpus
/// (ibatm_fuzz_write_seeds), tests/regression/fuzz_replay_test.cpp replays them.
#pragma once

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ibatm::fuzz {

struct Seed {
    std::string name;
    std::string bytes;
};

namespace detail {

template <class T>
void append(std::string& out, T v, bool bigEndian = false)
{
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (bigEndian) std::reverse(b, b + sizeof(T));
    out.append(b, sizeof(T));
}

/// The gzip stream of `data` (NRRD's "encoding: gzip").
inline std::string gzip(const std::string& data)
{
    z_stream z{};
    if (deflateInit2(&z, Z_BEST_COMPRESSION, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
        throw std::runtime_error("deflateInit2");
    std::string out(deflateBound(&z, uLong(data.size())) + 32, '\0');
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
    z.avail_in = uInt(data.size());
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = uInt(out.size());
    deflate(&z, Z_FINISH);
    out.resize(z.total_out);
    deflateEnd(&z);
    return out;
}

/// The six-byte layout prefix fuzzRaw reads: dims (1 + b % 16), type, big endian, header bytes.
inline std::string rawPrefix(int nx, int ny, int nz, int type, bool bigEndian, int headerBytes)
{
    return {char(nx - 1), char(ny - 1), char(nz - 1), char(type), char(bigEndian), char(headerBytes)};
}

}  // namespace detail

/// Seeds of the "raw" or "nrrd" target (empty for any other).
inline std::vector<Seed> volumeSeeds(const std::string& target)
{
    using detail::append;
    std::vector<Seed> seeds;
    if (target == "raw") {
        // Types as fuzzRaw numbers them: 0 uint8, 1 uint16, 2 int16, 3 float32, 4 float64.
        std::string u8 = detail::rawPrefix(2, 2, 2, 0, false, 0);
        for (int i = 0; i < 8; ++i) u8 += char(10 * i);
        seeds.push_back({"uint8_2x2x2", u8});
        std::string f32 = detail::rawPrefix(4, 1, 1, 3, false, 0);
        for (float v : {std::numeric_limits<float>::quiet_NaN(), 1.0f, std::numeric_limits<float>::infinity(),
                        -std::numeric_limits<float>::infinity()})
            append(f32, v);
        seeds.push_back({"float32_nan_inf", f32});
        std::string f64 = detail::rawPrefix(1, 1, 3, 4, false, 0);
        for (double v : {0.0, 1e-300, 1.0}) append(f64, v);
        seeds.push_back({"float64_1x1x3", f64});
        std::string i16 = detail::rawPrefix(2, 1, 2, 2, true, 3) + "HDR";
        for (int16_t v : {int16_t(-5), int16_t(5), int16_t(-100), int16_t(7)}) append(i16, v, true);
        seeds.push_back({"int16_big_header", i16});
    } else if (target == "nrrd") {
        std::string shorts;
        for (int i = 0; i < 24; ++i) append(shorts, int16_t(100 * i - 1000));
        const std::string shortHeader = "NRRD0004\ntype: short\ndimension: 3\nsizes: 2 3 4\nspacings: 1 0.5 2\n"
                                        "endian: little\nencoding: ";
        seeds.push_back({"short_raw.nrrd", shortHeader + "raw\n\n" + shorts});
        seeds.push_back({"short_gzip.nrrd", shortHeader + "gzip\n\n" + detail::gzip(shorts)});
        seeds.push_back({"float_ascii.nrrd",
                         "NRRD0005\n# comment\ntype: float\ndimension: 3\nsizes: 2 2 1\n"
                         "space directions: (1,0,0) (0,2,0) (0,0,1)\nspace origin: (0,0,0)\nencoding: ascii\n\n"
                         "0 1.5 nan 3\n"});
        seeds.push_back({"uchar_skip.nrrd",
                         "NRRD0003\ntype: uchar\ndimension: 3\nsizes: 2 1 1\nbyte skip: 2\nencoding: raw\n\nxx\x01\x02"});
    }
    return seeds;
}

}  // namespace ibatm::fuzz
