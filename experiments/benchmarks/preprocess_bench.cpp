// Voxels per second of the preprocessing passes (core/voxel_passes.h) on the 256³
// Marschner–Lobb volume, as float32 and as uint16, on 1 and 2 threads:
//
//   build/ibatm_bench_preprocess --benchmark_counters_tabular=true
//
// `gradient_max` is G by the float screen (core/gradient_max.cpp), `gradient_max_full` by
// the double gradient of every voxel (its reference). `pack_warm` writes the packed
// layout into memory touched before (what the pass itself costs); `pack_fresh` into a
// new allocation each time, as `ibatm render` does, so it includes the kernel's first
// touch of the pages (on VMs that back memory lazily, the larger part). Counter `Mvox`:
// M voxels per second of wall time. Read the `_max` rows' Mvox (the least disturbed
// repetition) and the `_min` rows' time.
#include "core/generators.h"
#include "core/huge_page_allocator.h"
#include "core/volume.h"
#include "core/voxel_passes.h"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

namespace ibatm {
namespace {

/// The 256³ Marschner–Lobb volume stored as `type` (uint16: its range mapped onto 0–65535).
const RawGrid& mlGrid(VoxelType type)
{
    static std::map<VoxelType, RawGrid> cache;
    if (!cache.count(type)) {
        RawGrid f = makeMarschnerLobb({256, 256, 256});
        if (type == VoxelType::UInt16) {
            const ValueRange r = scanValueRange(f);
            RawGrid g = f;
            g.type = type;
            g.data.assign(f.voxelCount() * 2, std::byte{0});
            for (size_t i = 0; i < f.voxelCount(); ++i) {
                const auto v = uint16_t(std::lround(65535.0 * (f.at(i) - r.min) / (r.max - r.min)));
                std::memcpy(g.data.data() + 2 * i, &v, 2);
            }
            f = std::move(g);
        }
        cache.emplace(type, std::move(f));
    }
    return cache.at(type);
}

enum class Pass { Range, GradientMax, GradientMaxFull, PackWarm, PackFresh, Cells };

void pass(benchmark::State& state, VoxelType type, Pass which)
{
    const tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(state.range(0)));
    const RawGrid& grid = mlGrid(type);
    const ValueRange r = scanValueRange(grid);
    const double g = gradientMax(grid, r.min, r.max);
    const auto strides = packedStridesFor(grid.dims);
    const size_t records = size_t(packedRecordCount(grid.dims, strides));
    VoxelArray warm(which == Pass::PackWarm ? 4 * records : 0, 0.0f);
    std::vector<CellRange> cells;
    for (auto _ : state) {
        switch (which) {
        case Pass::Range: benchmark::DoNotOptimize(scanValueRange(grid)); break;
        case Pass::GradientMax: benchmark::DoNotOptimize(gradientMax(grid, r.min, r.max)); break;
        case Pass::GradientMaxFull: benchmark::DoNotOptimize(gradientMaxOfEveryVoxel(grid, r.min, r.max)); break;
        case Pass::PackWarm: packValueGradients(grid, r.min, r.max, g, strides, warm.data(), &cells); break;
        case Pass::PackFresh: {
            VoxelArray fresh(4 * records);  // uninitialised: the pass touches it first
            packValueGradients(grid, r.min, r.max, g, strides, fresh.data(), &cells);
            benchmark::DoNotOptimize(fresh.data());
            break;
        }
        case Pass::Cells: benchmark::DoNotOptimize(cellRanges(grid, r.min, r.max, g, 8)); break;
        }
        benchmark::ClobberMemory();
    }
    state.counters["Mvox"] = benchmark::Counter(double(grid.voxelCount()) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

void repeated(benchmark::internal::Benchmark* b)
{
    b->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(0.2)->Repetitions(5);
    b->ComputeStatistics("min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });
    b->ComputeStatistics("max", [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); });
}

#define IBATM_PASS_BENCH(name, type)                                                         \
    BENCHMARK_CAPTURE(pass, name##_range, VoxelType::type, Pass::Range)->Apply(repeated);     \
    BENCHMARK_CAPTURE(pass, name##_gradient_max, VoxelType::type, Pass::GradientMax)->Apply(repeated); \
    BENCHMARK_CAPTURE(pass, name##_gradient_max_full, VoxelType::type, Pass::GradientMaxFull)->Apply(repeated); \
    BENCHMARK_CAPTURE(pass, name##_pack_warm, VoxelType::type, Pass::PackWarm)->Apply(repeated);       \
    BENCHMARK_CAPTURE(pass, name##_pack_fresh, VoxelType::type, Pass::PackFresh)->Apply(repeated);     \
    BENCHMARK_CAPTURE(pass, name##_cells, VoxelType::type, Pass::Cells)->Apply(repeated);
IBATM_PASS_BENCH(float32, Float32)
IBATM_PASS_BENCH(uint16, UInt16)

}  // namespace
}  // namespace ibatm

BENCHMARK_MAIN();
