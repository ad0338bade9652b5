// packValueGradients() writes whole cache lines where its records start on one (AVX-512)
// and four records at a time elsewhere: the records and cells must not depend on where the
// layout starts, streamed or not (tests/unit/voxel_passes_test.cpp holds the other path to
// SPEC §2's formula).
#include "core/volume.h"
#include "core/voxel_passes.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

namespace ibatm {
namespace {

RawGrid randomFloats(const std::array<int64_t, 3>& dims, uint32_t seed)
{
    RawGrid g;
    g.dims = dims;
    g.spacing = {1.0, 0.7, 2.0};
    g.type = VoxelType::Float32;
    g.data.resize(g.voxelCount() * sizeof(float));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-3.0f, 5.0f);
    for (size_t i = 0; i < g.voxelCount(); ++i) {
        const float v = u(rng);
        std::memcpy(g.data.data() + i * sizeof(float), &v, sizeof v);
    }
    return g;
}

TEST(PackAlignment, TheRecordsAndCellsDoNotDependOnWhereTheLayoutStarts)
{
    // Rows of 64 voxels and more start on a cache line; 203 × 160 × 130 is streamed.
    for (const std::array<int64_t, 3> dims : {std::array<int64_t, 3>{70, 33, 9}, {203, 160, 130}, {9, 5, 4}}) {
        SCOPED_TRACE(std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]));
        const RawGrid g = randomFloats(dims, uint32_t(dims[0]));
        const ValueRange r = scanValueRange(g);
        const double gMax = gradientMax(g, r.min, r.max);
        const auto strides = packedStridesFor(dims);
        const size_t floats = 4 * size_t(packedRecordCount(dims, strides));
        std::vector<float> a(floats + 32), b(floats + 32);
        auto onLine = [](float* p) { return p + (64 - reinterpret_cast<uintptr_t>(p) % 64) % 64 / sizeof(float); };
        float* lined = onLine(a.data());
        float* offset = onLine(b.data()) + 4;  // 16 bytes past a line
        std::vector<CellRange> cellsLined, cellsOffset;
        packValueGradients(g, r.min, r.max, gMax, strides, lined, &cellsLined);
        packValueGradients(g, r.min, r.max, gMax, strides, offset, &cellsOffset);
        ASSERT_EQ(std::memcmp(lined, offset, floats * sizeof(float)), 0);
        ASSERT_EQ(cellsLined.size(), cellsOffset.size());
        for (size_t c = 0; c < cellsLined.size(); ++c) {
            ASSERT_EQ(cellsLined[c].sMin, cellsOffset[c].sMin);
            ASSERT_EQ(cellsLined[c].sMax, cellsOffset[c].sMax);
            ASSERT_EQ(cellsLined[c].gMax, cellsOffset[c].gMax);
        }
    }
}

}  // namespace
}  // namespace ibatm
