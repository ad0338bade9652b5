#include "core/checksum.h"

#include "core/errors.h"

#include <xxhash.h>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <new>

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
    // XXH3 runs at memory speed, so a volume's digest costs about what reading it does.
    std::unique_ptr<XXH3_state_t, decltype(&XXH3_freeState)> state(XXH3_createState(), &XXH3_freeState);
    if (!state || XXH3_64bits_reset(state.get()) != XXH_OK) throw std::bad_alloc();
    std::vector<char> buf(size_t(4) << 20);
    for (const auto& f : files) {
        std::unique_ptr<std::FILE, decltype(&std::fclose)> in(std::fopen(f.c_str(), "rb"), &std::fclose);
        if (!in) throw IoError(f, "cannot open for reading");
        for (;;) {
            const size_t n = std::fread(buf.data(), 1, buf.size(), in.get());
            XXH3_64bits_update(state.get(), buf.data(), n);
            if (n < buf.size()) break;
        }
        if (std::ferror(in.get())) throw IoError(f, "read failed");
    }
    char hex[32];
    std::snprintf(hex, sizeof hex, "xxh3:%016llx", static_cast<unsigned long long>(XXH3_64bits_digest(state.get())));
    return hex;
}

}  // namespace ibatm
