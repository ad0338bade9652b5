#include "core/checksum.h"

#include "core/errors.h"

#include <xxhash.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <cstdio>
#include <memory>
#include <new>
#include <system_error>
#include <vector>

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

using Xxh3State = std::unique_ptr<XXH3_state_t, decltype(&XXH3_freeState)>;

Xxh3State newXxh3()
{
    Xxh3State state(XXH3_createState(), &XXH3_freeState);
    if (!state || XXH3_64bits_reset(state.get()) != XXH_OK) throw std::bad_alloc();
    return state;
}

/// Hashes the file's bytes from its start, `limit` of them at most (all by default).
void hashFile(XXH3_state_t* state, const std::string& f, uint64_t limit = UINT64_MAX)
{
    std::unique_ptr<std::FILE, decltype(&std::fclose)> in(std::fopen(f.c_str(), "rb"), &std::fclose);
    if (!in) throw IoError(f, "cannot open for reading");
    std::vector<char> buf(size_t(std::min<uint64_t>(limit, uint64_t(4) << 20)));
    while (limit > 0) {
        const size_t want = size_t(std::min<uint64_t>(limit, buf.size()));
        const size_t n = std::fread(buf.data(), 1, want, in.get());
        XXH3_64bits_update(state, buf.data(), n);
        limit -= n;
        if (n < want) break;
    }
    if (std::ferror(in.get())) throw IoError(f, "read failed");
}

std::string digest(XXH3_state_t* state)
{
    char hex[32];
    std::snprintf(hex, sizeof hex, "xxh3:%016llx", static_cast<unsigned long long>(XXH3_64bits_digest(state)));
    return hex;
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
    const Xxh3State state = newXxh3();
    for (const auto& f : files) hashFile(state.get(), f);
    return digest(state.get());
}

std::string checksumFileWithTail(const std::string& path, const std::byte* tail, uint64_t size)
{
    std::error_code ec;
    const uint64_t total = std::filesystem::file_size(path, ec);
    if (ec) throw IoError(path, "cannot read: " + ec.message());
    if (total < size) throw IoError(path, "the file is shorter than the bytes read from it");
    const Xxh3State state = newXxh3();
    hashFile(state.get(), path, total - size);
    XXH3_64bits_update(state.get(), tail, size_t(size));
    return digest(state.get());
}

}  // namespace ibatm
