// Replays every libFuzzer input kept in the tree through the fuzz targets' bodies
// (tests/fuzz/fuzz_targets.h): the seeds (built in tests/fuzz/seeds.h for the volume
// readers, YAML files in tests/fuzz/corpus/config/) and
// every crash, timeout or OOM that scripts/fuzz.sh found (tests/regression/fuzz/<target>/).
// A finding that comes back crashes or aborts this test; a fixed one passes quietly.
#include "fuzz/fuzz_targets.h"
#include "fuzz/seeds.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

namespace ibatm {
namespace {

namespace fs = std::filesystem;

/// Replays the target's seeds built in code, then every file of its seed and finding
/// folders; returns how many.
size_t replay(const std::string& target, int (*body)(const uint8_t*, size_t))
{
    size_t n = 0;
    for (const auto& seed : fuzz::volumeSeeds(target)) {
        SCOPED_TRACE(seed.name);
        EXPECT_EQ(body(reinterpret_cast<const uint8_t*>(seed.bytes.data()), seed.bytes.size()), 0);
        ++n;
    }
    for (const char* root : {"/tests/fuzz/corpus/", "/tests/regression/fuzz/"}) {
        const fs::path dir = fs::path(IBATM_SOURCE_DIR + std::string(root) + target);
        if (!fs::is_directory(dir)) continue;
        std::vector<fs::path> files;
        for (const auto& e : fs::directory_iterator(dir))
            if (e.is_regular_file() && e.path().filename().string()[0] != '.') files.push_back(e.path());
        std::sort(files.begin(), files.end());
        for (const auto& f : files) {
            SCOPED_TRACE(f.string());
            std::ifstream in(f, std::ios::binary);
            const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            EXPECT_EQ(body(bytes.data(), bytes.size()), 0);
            ++n;
        }
    }
    return n;
}

/// The seeds built in code are valid inputs, not only harmless ones: each one reads.
TEST(FuzzReplay, VolumeSeedsRead)
{
    for (const auto& seed : fuzz::volumeSeeds("nrrd")) {
        SCOPED_TRACE(seed.name);
        const std::string path = fuzz::writeScratch("seed.nrrd", reinterpret_cast<const uint8_t*>(seed.bytes.data()),
                                                    seed.bytes.size());
        EXPECT_NO_THROW(readNrrd(path));
    }
    for (const auto& seed : fuzz::volumeSeeds("raw")) {
        SCOPED_TRACE(seed.name);
        const auto* d = reinterpret_cast<const uint8_t*>(seed.bytes.data());
        RawLayout layout;
        for (int a = 0; a < 3; ++a) layout.dims[a] = 1 + d[a] % 16;
        layout.type = VoxelType(d[3] % 5);
        layout.bigEndian = d[4] & 1;
        layout.headerBytes = d[5] % 8;
        EXPECT_NO_THROW(readRawFile(fuzz::writeScratch("seed.raw", d + 6, seed.bytes.size() - 6), layout));
    }
}

TEST(FuzzReplay, Raw) { EXPECT_GE(replay("raw", fuzz::fuzzRaw), 4u); }
TEST(FuzzReplay, Nrrd) { EXPECT_GE(replay("nrrd", fuzz::fuzzNrrd), 4u); }
TEST(FuzzReplay, Config) { EXPECT_GE(replay("config", fuzz::fuzzConfig), 2u); }

}  // namespace
}  // namespace ibatm
