// ibatm_fuzz_write_seeds TARGET DIR: writes the target's seed inputs (tests/fuzz/seeds.h)
// into DIR, the starting corpus scripts/fuzz.sh gives libFuzzer.
#include "fuzz/seeds.h"

#include <cstdio>
#include <fstream>

int main(int argc, char** argv)
{
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s raw|nrrd DIR\n", argv[0]);
        return 2;
    }
    for (const auto& seed : ibatm::fuzz::volumeSeeds(argv[1])) {
        std::ofstream out(std::string(argv[2]) + "/" + seed.name, std::ios::binary);
        out << seed.bytes;
        if (!out) {
            std::fprintf(stderr, "cannot write %s/%s\n", argv[2], seed.name.c_str());
            return 1;
        }
    }
    return 0;
}
