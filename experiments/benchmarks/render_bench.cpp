// Samples per second of the render path on the peers' common view (../shared/peers):
// a 512² orthographic view of the 256³ Marschner–Lobb volume, step 1 voxel, grey ramp
// with opacity ramp to 0.01 (no ray terminates early), no shading.
//
//   build/ibatm_bench_render --benchmark_counters_tabular=true
//
// Each benchmark renders the whole image through renderFast() (the same call `ibatm
// render` makes) and reports M samples/s of wall time (counter `Msps`), with the thread
// count in the name; read the `_min` rows (least disturbed repetition) on shared
// machines. Gradients are computed once, outside the timing. `voxelType/...` renders
// the same view from the volume stored as each voxel type.
#include "core/generators.h"
#include "core/nrrd_reader.h"
#include "core/param_dict.h"
#include "core/openvdb_field.h"
#include "core/vdb_reader.h"
#include "core/renderer.h"
#include "measures/register_builtin.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <vector>

namespace ibatm {
namespace {

Volume& mlVolume()
{
    static Volume vol = [] {
        auto raw = std::make_shared<RawGrid>(makeMarschnerLobb({256, 256, 256}));
        Volume v;
        v.dense = std::make_shared<DenseField>(raw, std::nullopt);
        v.computeGradients();
        return v;
    }();
    return vol;
}

RenderSettings peerView(Mode mode, const std::vector<std::string>& measures, int threads)
{
    RenderSettings s;
    s.camera.type = CameraSettings::Type::Orbit;
    s.camera.azimuth = 34.992020198558663;  // direction (1, 0.7, 0.4)
    s.camera.elevation = 18.143595793043954;
    s.camera.zoom = 0.98149545762236370;    // frame 450 voxels = 255·√3 / zoom
    s.camera.width = s.camera.height = 512;
    s.sampling.step = 1.0;
    s.sampling.offset = 0.0;
    s.transfer.opacityScale = 0.01;
    s.compositing.mode = mode;
    s.threads = threads;
    ParamDict none(YAML::Node(YAML::NodeType::Map), nullptr);
    for (const auto& m : measures)
        s.compositing.measures.push_back({builtinMeasureRegistry().create(m, none), 1.0});
    return s;
}

/// Times renderFast of the peers' view, with its samples per render and per second.
void timeRenders(benchmark::State& state, const Volume& vol, const RenderSettings& s)
{
    int64_t samples = 0;
    for (auto _ : state) {
        const RenderResult r = renderFast(vol, s);
        samples += r.stats.samplesEvaluated;
        benchmark::DoNotOptimize(r.image.pixels.data());
    }
    state.counters["Msps"] = benchmark::Counter(double(samples) / 1e6, benchmark::Counter::kIsRate);
    // Per render, so that a repetition's rate is samples / its time (the `_min` row's
    // Msps is the minimum of the rates, i.e. the slowest repetition's).
    state.counters["samples"] = benchmark::Counter(double(samples), benchmark::Counter::kAvgIterations);
}

void run(benchmark::State& state, Mode mode, std::vector<std::string> measures)
{
    RenderSettings s = peerView(mode, measures, int(state.range(0)));
    // As render() does: measures that precompute from the volume (outside the timing).
    for (auto& m : s.compositing.measures)
        if (auto bound = m.measure->bind(mlVolume())) m.measure = std::move(bound);
    timeRenders(state, mlVolume(), s);
}

/// Six repetitions in ms of wall time, with their minimum: the machines are shared, and
/// the least disturbed repetition is the best estimate.
void repeated(benchmark::internal::Benchmark* b)
{
    b->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(0.2)->Repetitions(6);
    b->ComputeStatistics("min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });
}

void threadArgs(benchmark::internal::Benchmark* b)
{
    repeated(b->Arg(1)->Arg(2));
}

BENCHMARK_CAPTURE(run, dvr, Mode::Dvr, {})->Apply(threadArgs);
BENCHMARK_CAPTURE(run, mip, Mode::Mip, {})->Apply(threadArgs);
BENCHMARK_CAPTURE(run, mida, Mode::Mida, {})->Apply(threadArgs);
BENCHMARK_CAPTURE(run, ibatm_max_intensity, Mode::Ibatm, {"max_intensity"})->Apply(threadArgs);
BENCHMARK_CAPTURE(run, ibatm_max_intensity_max_gradient, Mode::Ibatm, {"max_intensity", "max_gradient"})
    ->Apply(threadArgs);
BENCHMARK_CAPTURE(run, ibatm_all_six, Mode::Ibatm,
                  {"max_intensity", "max_gradient", "gradient_increase", "intensity_increase",
                   "intensity_difference", "depth"})
    ->Apply(threadArgs);
BENCHMARK_CAPTURE(run, mgmp, Mode::Mgmp, {})->Apply(threadArgs);
// Measures that read the sample's position (default parameters: a focus sphere in the
// middle of the box; the variance over 5³ voxels).
BENCHMARK_CAPTURE(run, ibatm_focus_context, Mode::Ibatm, {"focus_context"})->Apply(threadArgs);
BENCHMARK_CAPTURE(run, ibatm_local_variance, Mode::Ibatm, {"local_variance"})->Apply(threadArgs);

/// The Marschner–Lobb volume stored as `type`: its range mapped onto the type's (integer
/// types rounded), so the normalised values match the float32 volume's to the type's
/// precision.
Volume& mlVolumeAs(VoxelType type)
{
    static std::map<VoxelType, Volume> cache;
    if (!cache.count(type)) {
        const RawGrid& f = mlVolume().dense->raw();
        RawGrid g = f;
        g.type = type;
        g.data.assign(f.voxelCount() * voxelTypeSize(type), std::byte{0});
        double lo = f.at(size_t(0)), hi = lo;
        for (size_t i = 0; i < f.voxelCount(); ++i) lo = std::min(lo, f.at(i)), hi = std::max(hi, f.at(i));
        for (size_t i = 0; i < f.voxelCount(); ++i) {
            const double s = (f.at(i) - lo) / (hi - lo);
            std::byte* p = g.data.data() + i * voxelTypeSize(type);
            auto put = [p](auto v) { std::memcpy(p, &v, sizeof v); };
            switch (type) {
            case VoxelType::UInt8: put(uint8_t(std::lround(255.0 * s))); break;
            case VoxelType::UInt16: put(uint16_t(std::lround(65535.0 * s))); break;
            case VoxelType::Int16: put(int16_t(std::lround(65535.0 * s) - 32768)); break;
            case VoxelType::Float32: put(float(f.at(i))); break;
            case VoxelType::Float64: put(f.at(i)); break;
            }
        }
        Volume v;
        v.dense = std::make_shared<DenseField>(std::make_shared<RawGrid>(std::move(g)), std::nullopt);
        v.computeGradients();
        cache[type] = v;
    }
    return cache[type];
}

/// The peers' view per voxel type (two threads). Every type is normalised to float
/// once at load (SPEC §1), so the render itself reads the same layout.
void voxelType(benchmark::State& state, VoxelType type, Mode mode, std::vector<std::string> measures)
{
    timeRenders(state, mlVolumeAs(type), peerView(mode, measures, 2));
}

#define IBATM_VOXEL_TYPE_BENCH(name, type)                                                                     \
    BENCHMARK_CAPTURE(voxelType, name##_dvr, VoxelType::type, Mode::Dvr, {})->Apply(repeated);                 \
    BENCHMARK_CAPTURE(voxelType, name##_ibatm2, VoxelType::type, Mode::Ibatm, {"max_intensity", "max_gradient"}) \
        ->Apply(repeated);
IBATM_VOXEL_TYPE_BENCH(uint8, UInt8)
IBATM_VOXEL_TYPE_BENCH(uint16, UInt16)
IBATM_VOXEL_TYPE_BENCH(int16, Int16)
IBATM_VOXEL_TYPE_BENCH(float32, Float32)
IBATM_VOXEL_TYPE_BENCH(float64, Float64)
#undef IBATM_VOXEL_TYPE_BENCH

}  // namespace
}  // namespace ibatm

namespace ibatm {
namespace {

/// A volume from the shared data folder (IBATM_DATA or ../shared/data), or null.
std::string dataPath(const std::string& name)
{
    const char* env = std::getenv("IBATM_DATA");
    for (const std::string& dir : {env ? std::string(env) : std::string(), std::string(IBATM_SOURCE_DIR "/../shared/data")}) {
        if (dir.empty()) continue;
        const std::string p = dir + "/" + name;
        if (std::ifstream(p)) return p;
    }
    return "";
}

RenderSettings orbitView(Mode mode, const std::vector<std::string>& measures, bool skipping)
{
    RenderSettings s = peerView(mode, measures, 2);
    s.camera.azimuth = 30;
    s.camera.elevation = 20;
    s.camera.zoom = 1.0;
    s.transfer.opacityScale = 1.0;  // CT: opaque structures, empty air around them
    s.skipping = skipping;
    return s;
}

/// A real CT volume with empty space around it: skipping on and off.
void ctSkipping(benchmark::State& state, std::string file, Mode mode, std::vector<std::string> measures)
{
    static std::map<std::string, Volume> cache;
    const std::string path = dataPath(file);
    if (path.empty()) {
        state.SkipWithError(("no " + file + " (set IBATM_DATA)").c_str());
        return;
    }
    if (!cache.count(path)) {
        Volume v;
        v.dense = std::make_shared<DenseField>(std::make_shared<RawGrid>(readNrrd(path).grid), std::nullopt);
        cache[path] = v;
    }
    Volume& vol = cache[path];
    const RenderSettings s = orbitView(mode, measures, state.range(0) != 0);
    int64_t evaluated = 0, nominal = 0;
    render(vol, s);  // gradients and macro cells, outside the timing
    for (auto _ : state) {
        const RenderResult r = renderFast(vol, s);
        evaluated += r.stats.samplesEvaluated;
        nominal += r.stats.samplesNominal;
    }
    state.counters["Msps_nominal"] = benchmark::Counter(double(nominal) / 1e6, benchmark::Counter::kIsRate);
    state.counters["samples"] = benchmark::Counter(double(evaluated), benchmark::Counter::kAvgIterations);
    state.counters["evaluated_share"] = double(evaluated) / double(std::max<int64_t>(nominal, 1));
}

void skipArgs(benchmark::internal::Benchmark* b)
{
    repeated(b->ArgName("skipping")->Arg(0)->Arg(1));
}

BENCHMARK_CAPTURE(ctSkipping, engine_dvr, "engine_256x256x128_uint8.nhdr", Mode::Dvr, {})->Apply(skipArgs);
BENCHMARK_CAPTURE(ctSkipping, engine_ibatm2, "engine_256x256x128_uint8.nhdr", Mode::Ibatm,
                  {"max_intensity", "max_gradient"})->Apply(skipArgs);
BENCHMARK_CAPTURE(ctSkipping, chest_dvr, "lidc2_chest_ct_256x256x133_uint8.nhdr", Mode::Dvr, {})->Apply(skipArgs);
BENCHMARK_CAPTURE(ctSkipping, chest_ibatm2, "lidc2_chest_ct_256x256x133_uint8.nhdr", Mode::Ibatm,
                  {"max_intensity", "max_gradient"})->Apply(skipArgs);

/// The sparse smoke VDB, as it is and padded with 4× empty space per axis (two inactive-
/// valued active voxels far out grow the active box 4× along each axis); the camera
/// frames the smoke the same way in both, so time should follow the voxels rays cross.
void sparseVdb(benchmark::State& state, Mode mode)
{
    const std::string path = dataPath("smoke_arnold_usd_test0030.vdb");
    if (path.empty()) {
        state.SkipWithError("no smoke_arnold_usd_test0030.vdb (set IBATM_DATA)");
        return;
    }
    static std::map<int, Volume> cache;
    const int padded = int(state.range(0));
    if (!cache.count(padded)) {
        const auto field = std::dynamic_pointer_cast<OpenVdbField>(readVdb(path, "", std::nullopt));
        openvdb::FloatGrid::Ptr grid = field->floatGrid().deepCopy();
        const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
        if (padded) {
            const openvdb::Coord ext = box.extents();
            grid->tree().setValueOn(box.min() - openvdb::Coord(ext.x() * 3 / 2, ext.y() * 3 / 2, ext.z() * 3 / 2), 0.0f);
            grid->tree().setValueOn(box.max() + openvdb::Coord(ext.x() * 3 / 2, ext.y() * 3 / 2, ext.z() * 3 / 2), 0.0f);
        }
        Volume v;
        const VolumeStats& st = field->stats();
        v.vdb = std::make_shared<OpenVdbField>(grid, path, std::array<double, 2>{st.windowLo, st.windowHi});
        cache[padded] = v;
    }
    Volume& vol = cache[padded];
    RenderSettings s = orbitView(mode, {}, true);
    s.transfer.opacityScale = 0.05;
    s.camera.zoom = padded ? 4.0 : 1.0;  // the padded box is 4× larger: the same framing
    render(vol, s);
    int64_t evaluated = 0;
    for (auto _ : state) evaluated += renderFast(vol, s).stats.samplesEvaluated;
    state.counters["Msps_evaluated"] = benchmark::Counter(double(evaluated) / 1e6, benchmark::Counter::kIsRate);
    state.counters["samples"] = benchmark::Counter(double(evaluated), benchmark::Counter::kAvgIterations);
}

void padArgs(benchmark::internal::Benchmark* b)
{
    repeated(b->ArgName("padded")->Arg(0)->Arg(1));
}

BENCHMARK_CAPTURE(sparseVdb, dvr, Mode::Dvr)->Apply(padArgs);
BENCHMARK_CAPTURE(sparseVdb, mip, Mode::Mip)->Apply(padArgs);

}  // namespace
}  // namespace ibatm

BENCHMARK_MAIN();
