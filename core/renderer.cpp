#include "core/renderer.h"

#include "core/dense_sampler.h"
#include "core/render_kernel.h"
#include "core/render_setup.h"
#include "core/tile_scheduler.h"
#include "core/vdb_field.h"

#include <algorithm>
#include <chrono>
#include <optional>

namespace ibatm {

const std::vector<std::string>& modeNames()
{
    static const std::vector<std::string> kNames = {"dvr", "ibatm", "mida", "mip",
                                                    "mgmp", "minip", "average", "attenuated_mip"};
    return kNames;
}

const char* modeName(Mode m) { return modeNames()[size_t(m)].c_str(); }

std::vector<ActiveMeasure> canonicalOrder(std::vector<ActiveMeasure> measures)
{
    std::stable_sort(measures.begin(), measures.end(), [](const ActiveMeasure& a, const ActiveMeasure& b) {
        return a.measure->info().name < b.measure->info().name;
    });
    return measures;
}

uint32_t requiredInputs(const RenderSettings& settings)
{
    uint32_t needs = kNeedValue;
    const Mode mode = settings.compositing.mode;
    if (mode == Mode::Ibatm)
        for (const auto& m : settings.compositing.measures) needs |= m.measure->info().needs;
    const bool classifies = mode == Mode::Dvr || mode == Mode::Ibatm || mode == Mode::Mida;
    if (classifies && (settings.transfer.cutsGradient() || settings.shading.enabled))
        needs |= kNeedGradient;
    if (mode == Mode::Mgmp) needs |= kNeedGradient;
    return needs;
}

/// The smallest empty cell worth a ray's walk (a macro-grid level). Beside 16 lanes
/// sampled in lock-step, a scalar walk over small cells costs more than the samples it
/// saves when samples are cheap: on CT dvr, walking from 8-voxel cells made skipping
/// 1.01× faster than none, from 32-voxel cells 1.17×. With gradients, or from a VDB
/// tree, a sample costs several times as much and 16-voxel cells pay best (ibatm with
/// two measures on the chest CT: 1.12× from 8-voxel cells, 1.18× from 16).
int walkLevel(const Volume& volume, uint32_t inputs) { return (inputs & kNeedGradient) || !volume.dense ? 1 : 2; }

std::optional<SkipCells> skipCellsFor(const Volume& volume, bool skipping, Mode mode, const TransferFunction& tf,
                                      uint32_t inputs)
{
    if (!skipping || !volume.macro || !crossesSpans(mode)) return std::nullopt;
    return std::optional<SkipCells>(std::in_place, *volume.macro, tf, walkLevel(volume, inputs));
}

Preparation prepareVolume(Volume& volume, uint32_t inputs, bool macroGrid, NativeVoxels after)
{
    auto msSince = [](std::chrono::steady_clock::time_point start) {
        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    };
    Preparation p;
    if (inputs & kNeedGradient) {
        const auto start = std::chrono::steady_clock::now();
        volume.computeGradients(after);
        p.gradientMs = msSince(start);
    }
    if (macroGrid) {
        const auto start = std::chrono::steady_clock::now();
        volume.buildMacroGrid();
        p.skipGridMs = msSince(start);
    }
    return p;
}

RenderResult renderFast(const Volume& volume, const RenderSettings& settings)
{
    const auto camera = makeCamera(settings.camera, settings.sampling, volume.geometry());
    const VolumeGeometry& geom = volume.geometry();
    const std::optional<SkipCells> skipCells = skipCellsFor(volume, settings.skipping, settings.compositing.mode,
                                                            settings.transfer, requiredInputs(settings));
    const SkipCells* cells = skipCells ? &*skipCells : nullptr;
    if (volume.dense) {
        const DenseSampler sampler(*volume.dense);
        return renderTiles(*camera, settings, [&] {
            return RayKernel<DenseSampler>(settings, sampler, geom, volume.macro.get(), cells);
        });
    }
    return renderTiles(*camera, settings, [&] {
        // One VDB sampler (with its own value accessors) per tile, hence per thread.
        return RayKernel<VdbField::Sampler>(settings, volume.vdb->sampler(), geom, volume.macro.get(), cells);
    });
}

namespace {

RenderResult renderWith(Volume& volume, const RenderSettings& unbound, NativeVoxels after)
{
    // Measures that precompute from the volume get their bound copies.
    RenderSettings settings = unbound;
    const auto bindStart = std::chrono::steady_clock::now();
    for (auto& m : settings.compositing.measures) {
        if (m.bound) continue;
        if (auto bound = m.measure->bind(volume)) m.measure = std::move(bound);
        m.bound = true;
    }
    const double bindMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - bindStart).count();
    const Preparation prep = prepareVolume(volume, requiredInputs(settings),
                                           settings.skipping && settings.precision == Precision::Float, after);
    RenderResult r = settings.precision == Precision::Double ? renderReference(volume, settings)
                                                             : renderFast(volume, settings);
    r.stats.gradientMs = prep.gradientMs;
    if (volume.dense) r.stats.volumeBytes = volume.dense->volumeBytes();
    if (requiredInputs(settings) & kNeedGradient)
        r.stats.gradientLayout = volume.dense ? gradientLayoutName(volume.dense->gradientLayout()) : "vdb";
    r.stats.skipGridMs = prep.skipGridMs;
    r.stats.bindMs = bindMs;
    return r;
}

}  // namespace

RenderResult render(Volume& volume, const RenderSettings& settings)
{
    return renderWith(volume, settings, NativeVoxels::Keep);
}

RenderResult renderOnce(Volume&& volume, const RenderSettings& settings)
{
    // With g, the fast path samples s from the packed records too, never the native voxels.
    const bool recordsOnly = settings.precision == Precision::Float && (requiredInputs(settings) & kNeedGradient);
    Volume last = std::move(volume);
    if (last.dense) {
        GradientPolicy policy = last.dense->gradientPolicy();
        policy.rendersOnce = true;
        last.dense->setGradientPolicy(policy);
    }
    return renderWith(last, settings, recordsOnly ? NativeVoxels::Release : NativeVoxels::Keep);
}

}  // namespace ibatm
