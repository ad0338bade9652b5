#include "core/checksum.h"

#include "core/errors.h"

#include <cstdint>
#include <cstdio>
#include <fstream>

namespace ibatm {

namespace {

constexpr uint64_t kOffset = 0xcbf29ce484222325ull, kPrime = 0x100000001b3ull;

void mix(uint64_t& h, const char* p, size_t n)
{
    for (size_t i = 0; i < n; ++i) {
        h ^= uint64_t(static_cast<unsigned char>(p[i]));
        h *= kPrime;
    }
}

std::string format(uint64_t h)
{
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
    return std::string("fnv1a64:") + hex;
}

}  // namespace

std::string fnv1a64(const std::string& text)
{
    uint64_t h = kOffset;
    mix(h, text.data(), text.size());
    return format(h);
}

std::string checksumFiles(const std::vector<std::string>& files)
{
    uint64_t h = kOffset;
    std::vector<char> buf(1 << 20);
    for (const auto& f : files) {
        std::ifstream in(f, std::ios::binary);
        if (!in) throw IoError(f, "cannot open for reading");
        while (in) {
            in.read(buf.data(), std::streamsize(buf.size()));
            mix(h, buf.data(), size_t(in.gcount()));
        }
        if (in.bad()) throw IoError(f, "read failed");
    }
    return format(h);
}

}  // namespace ibatm
