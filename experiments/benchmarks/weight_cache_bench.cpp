// The explorer's weight moves (core/weight_cache.h) on a CT-like scene: the 256³
// Shepp–Logan phantom with 10 % noise (a CT's rises of the running maxima along a ray:
// some 20 runs per ray, as the engine CT has) at 512², step 0.5, shading on, ibatm with
// max_intensity and max_gradient (as the explorer's latency run on the engine CT), on 2
// threads:
//   frame/render: render() of the frame, as the explorer renders it without a cache;
//   frame/record: WeightCache::record, the first weight move's walk;
//   frame/composite: WeightCache::composite for another max_gradient weight, each
//     later weight move (counters: runs per ray, the cache's MB).
//
//   build/ibatm_bench_weight_cache --benchmark_report_aggregates_only=true
//
// Wall times; the `_min` rows are the least disturbed repetition.
#include "core/generators.h"
#include "core/param_dict.h"
#include "core/weight_cache.h"
#include "measures/register_builtin.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

namespace ibatm {
namespace {

Volume& phantom()
{
    static Volume phantomVolume = [] {
        auto grid = std::make_shared<RawGrid>(makeSheppLogan({256, 256, 256}, 1));
        const RawGrid noise = makeNoise(grid->dims, 7);
        float* v = reinterpret_cast<float*>(grid->data.data());
        const float* n = reinterpret_cast<const float*>(noise.data.data());
        for (size_t i = 0; i < grid->voxelCount(); ++i) v[i] = 0.9f * v[i] + 0.1f * n[i];
        Volume vol;
        vol.dense = std::make_shared<DenseField>(grid, std::nullopt);
        vol.computeGradients();
        vol.buildMacroGrid();
        return vol;
    }();
    return phantomVolume;
}

RenderSettings frame(double wGradient)
{
    RenderSettings s;
    s.camera.type = CameraSettings::Type::Orbit;
    s.camera.azimuth = 35;
    s.camera.elevation = 45;
    s.camera.zoom = 1.5;
    s.camera.width = s.camera.height = 512;
    s.sampling.step = 0.5;
    s.transfer.opacityScale = 0.15;
    s.shading.enabled = true;
    s.compositing.mode = Mode::Ibatm;
    s.threads = 2;
    ParamDict none(YAML::Node(YAML::NodeType::Map), nullptr);
    const MeasureRegistry& reg = builtinMeasureRegistry();
    s.compositing.measures = {{reg.create("max_intensity", none), 1.0}, {reg.create("max_gradient", none), wGradient}};
    return s;
}

void renderBench(benchmark::State& state)
{
    Volume& vol = phantom();
    const RenderSettings s = frame(1.0);
    for (auto _ : state) benchmark::DoNotOptimize(render(vol, s).image.pixels.data());
}

void recordBench(benchmark::State& state)
{
    Volume& vol = phantom();
    const RenderSettings s = frame(1.0);
    for (auto _ : state) {
        const auto cache = WeightCache::record(vol, s, uint64_t(4) << 30);
        if (!cache) state.SkipWithError("not recorded");
        benchmark::DoNotOptimize(cache->bytes());
    }
}

void compositeBench(benchmark::State& state)
{
    Volume& vol = phantom();
    const auto cache = WeightCache::record(vol, frame(1.0), uint64_t(4) << 30);
    const RenderSettings s = frame(0.37);
    for (auto _ : state) benchmark::DoNotOptimize(cache->composite(s).image.pixels.data());
    // Run slots per ray: a packet's rays are padded to its longest.
    state.counters["runs_per_ray"] = double(cache->runs()) / double(std::max<int64_t>(1, cache->recording().rays));
    state.counters["MB"] = double(cache->bytes()) * 1e-6;
}

void repeated(benchmark::internal::Benchmark* b)
{
    b->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(0.5)->Repetitions(5);
    b->ComputeStatistics("min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });
}

BENCHMARK(renderBench)->Name("frame/render")->Apply(repeated);
BENCHMARK(recordBench)->Name("frame/record")->Apply(repeated);
BENCHMARK(compositeBench)->Name("frame/composite")->Apply(repeated);

}  // namespace
}  // namespace ibatm

BENCHMARK_MAIN();
