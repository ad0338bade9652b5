// One walk for many weight vectors (core/batch_render.h) against separate renders, on
// the peers' volume (256³ Marschner–Lobb) seen as in configs/bench/peer_view_ml256.yaml
// at 256², ibatm with max_intensity and max_gradient:
//   gridBench/batched|separate/N: the N × N grid of weights over linspace(0, 1, N)² (N = 11:
//     121 renders; N = 3: 9), renderBatch against one render() each, in the same run;
//   kBench/K: renderBatch of K weight vectors (K = 1 … 128; K = 1 is render() itself);
//   chunkBench/C: the 121-point grid in walks of at most C renders;
//   transferBench/batched|separate/S: dvr at 11 opacity scales, step S/4 voxels.
//
//   build/ibatm_bench_batch --benchmark_out=batch.json --benchmark_out_format=json
//   /usr/bin/python3 experiments/benchmarks/batch_report.py batch.json results/bench
//
// Times are wall time of one thread (the machines are shared: the `_min` rows, the least
// disturbed of the repetitions, are the estimate). Gradients, the macro cells and the
// volume are made once, outside the timing; each render() still makes what it makes.
#include "core/batch_render.h"
#include "core/generators.h"
#include "core/param_dict.h"
#include "measures/register_builtin.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <limits>
#include <vector>

#include <malloc.h>

namespace ibatm {
namespace {

Volume& mlVolume()
{
    static Volume vol = [] {
        auto raw = std::make_shared<RawGrid>(makeMarschnerLobb({256, 256, 256}));
        Volume v;
        v.dense = std::make_shared<DenseField>(raw, std::nullopt);
        v.computeGradients();
        v.buildMacroGrid();
        return v;
    }();
    return vol;
}

/// configs/bench/peer_view_ml256.yaml at 256², ibatm with the two max measures.
RenderSettings peerView(double wIntensity, double wGradient)
{
    RenderSettings s;
    s.camera.type = CameraSettings::Type::Orbit;
    s.camera.azimuth = 34.992020198558663;  // direction (1, 0.7, 0.4)
    s.camera.elevation = 18.143595793043954;
    s.camera.zoom = 0.98149545762236370;    // frame 450 voxels = 255·√3 / zoom
    s.camera.width = s.camera.height = 256;
    s.sampling.step = 1.0;
    s.sampling.offset = 0.0;
    s.transfer.opacityScale = 0.01;
    s.compositing.mode = Mode::Ibatm;
    s.threads = 1;
    ParamDict none(YAML::Node(YAML::NodeType::Map), nullptr);
    const MeasureRegistry& reg = builtinMeasureRegistry();
    // Weight 0 leaves a measure out, as a config's weights map does (render_config.cpp).
    if (wIntensity > 0) s.compositing.measures.push_back({reg.create("max_intensity", none), wIntensity});
    if (wGradient > 0) s.compositing.measures.push_back({reg.create("max_gradient", none), wGradient});
    return s;
}

/// The n × n grid over max_intensity × max_gradient, linspace(0, 1, n) each.
std::vector<RenderSettings> grid(int n)
{
    std::vector<RenderSettings> out;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) out.push_back(peerView(double(i) / (n - 1), double(j) / (n - 1)));
    return out;
}

/// k weight vectors spread over (0, 1]² (a 2-D Halton set), both measures in each.
std::vector<RenderSettings> vectors(int k)
{
    auto halton = [](int i, int base) {
        double f = 1, r = 0;
        for (; i > 0; i /= base) f /= base, r += f * (i % base);
        return r;
    };
    std::vector<RenderSettings> out;
    for (int i = 1; i <= k; ++i) out.push_back(peerView(0.05 + 0.95 * halton(i, 2), 0.05 + 0.95 * halton(i, 3)));
    return out;
}

void timeBatch(benchmark::State& state, const std::vector<RenderSettings>& settings, bool batched)
{
    Volume& vol = mlVolume();
    int64_t samples = 0;
    for (auto _ : state) {
        if (batched) {
            const auto results = renderBatch(vol, settings);
            samples += results.front().stats.samplesEvaluated;
            benchmark::DoNotOptimize(results.back().image.pixels.data());
        } else {
            // Kept, as renderBatch keeps them: the same images in memory at the end.
            std::vector<RenderResult> results;
            results.reserve(settings.size());
            for (const auto& s : settings) {
                results.push_back(render(vol, s));
                samples += results.back().stats.samplesEvaluated;
            }
            benchmark::DoNotOptimize(results.back().image.pixels.data());
        }
    }
    state.counters["renders"] = double(settings.size());
    state.counters["samples"] = benchmark::Counter(double(samples), benchmark::Counter::kAvgIterations);
}

void gridBench(benchmark::State& state, bool batched) { timeBatch(state, grid(int(state.range(0))), batched); }

/// Transfer functions instead of weights: dvr at 11 opacity scales (0.002 … 0.02), at
/// step `range(0)` / 4 voxels (step ≠ 1 corrects every opacity, a pow per sample and
/// transfer function).
std::vector<RenderSettings> opacitySweep(double step)
{
    std::vector<RenderSettings> out;
    for (int i = 0; i < 11; ++i) {
        RenderSettings s = peerView(0, 0);
        s.compositing.mode = Mode::Dvr;
        s.sampling.step = step;
        s.transfer.opacityScale = 0.002 + 0.0018 * i;
        out.push_back(s);
    }
    return out;
}
void transferBench(benchmark::State& state, bool batched)
{
    timeBatch(state, opacitySweep(double(state.range(0)) / 4), batched);
}

/// The 11 × 11 grid in walks of at most `range(0)` renders (renderBatch's chunk size).
void chunkBench(benchmark::State& state)
{
    Volume& vol = mlVolume();
    const std::vector<RenderSettings> settings = grid(11);
    for (auto _ : state) {
        const auto results = renderBatch(vol, settings, nullptr, size_t(state.range(0)));
        benchmark::DoNotOptimize(results.back().image.pixels.data());
    }
    state.counters["renders"] = double(settings.size());
}
void kBench(benchmark::State& state) { timeBatch(state, vectors(int(state.range(0))), true); }

/// Repetitions in ms of wall time, with their minimum (the least disturbed repetition).
void repeated(benchmark::internal::Benchmark* b, int repetitions)
{
    b->UseRealTime()->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(repetitions);
    b->ComputeStatistics("min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });
}

BENCHMARK_CAPTURE(gridBench, batched, true)->Arg(11)->Arg(3)->Apply([](auto* b) { repeated(b, 5); });
BENCHMARK_CAPTURE(gridBench, separate, false)->Arg(11)->Arg(3)->Apply([](auto* b) { repeated(b, 3); });
BENCHMARK(kBench)->RangeMultiplier(2)->Range(1, 128)->Apply([](auto* b) { repeated(b, 5); });
BENCHMARK_CAPTURE(transferBench, batched, true)->Arg(4)->Arg(2)->Apply([](auto* b) { repeated(b, 3); });
BENCHMARK_CAPTURE(transferBench, separate, false)->Arg(4)->Arg(2)->Apply([](auto* b) { repeated(b, 3); });
BENCHMARK(chunkBench)->RangeMultiplier(2)->Range(8, 128)->Apply([](auto* b) { repeated(b, 3); });

}  // namespace
}  // namespace ibatm

// Freed memory stays in the process (no trimming; the 1 MiB images come from the heap,
// not mmap): on this VM a fresh 4 KiB page costs ~17 µs of CPU, so 121 fresh images cost
// ~0.5 s in either path, and the repetitions after the first compare the rendering.
int main(int argc, char** argv)
{
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
