/// @file batch_render.cpp
/// @brief renderBatch(): settings grouped by sharesWalk(), each group one walk of the
/// rays (BatchKernel), in chunks of at most kMembersPerWalk renders.
#include "core/batch_render.h"

#include "core/batch_kernel.h"
#include "core/dense_sampler.h"
#include "core/render_setup.h"
#include "core/tile_scheduler.h"
#include "core/vdb_field.h"

#include <tbb/blocked_range2d.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <string>

namespace ibatm {

namespace {

// A field added to one of these changes what sharesWalk must compare: decide whether it
// changes the walk, compare it below, then update the size.
static_assert(sizeof(CameraSettings) == 72, "CameraSettings changed: does sharesWalk compare the new field?");
static_assert(sizeof(SamplingSettings) == 32, "SamplingSettings changed: does sharesWalk compare the new field?");
static_assert(sizeof(Shading) == 40, "Shading changed: does sharesWalk compare the new field?");
static_assert(sizeof(TransferFunction) == 64, "TransferFunction changed: does sharesWalk compare the new field?");

bool sameCamera(const CameraSettings& a, const CameraSettings& b)
{
    return a.type == b.type && a.axis == b.axis && a.axisSign == b.axisSign && a.azimuth == b.azimuth &&
           a.elevation == b.elevation && a.perspective == b.perspective && a.fov == b.fov && a.zoom == b.zoom &&
           a.roll == b.roll && a.width == b.width && a.height == b.height;
}

bool sameSampling(const SamplingSettings& a, const SamplingSettings& b)
{
    return a.step == b.step && a.offset == b.offset && a.jitter == b.jitter && a.seed == b.seed;
}

bool sameTransfer(const TransferFunction& a, const TransferFunction& b)
{
    return a.points == b.points && a.opacityScale == b.opacityScale && a.intensityLo == b.intensityLo &&
           a.intensityHi == b.intensityHi && a.gradientLo == b.gradientLo && a.gradientHi == b.gradientHi;
}

bool sameShading(const Shading& a, const Shading& b)
{
    if (!a.enabled && !b.enabled) return true;  // the parameters are not used
    return a.enabled == b.enabled && a.ambient == b.ambient && a.diffuse == b.diffuse && a.specular == b.specular &&
           a.shininess == b.shininess;
}

/// The modes BatchKernel composites: dvr and ibatm (eq. 4 and 10), and mida except
/// Voreen's blend inside the loop.
bool batchable(const RenderSettings& s)
{
    const auto& c = s.compositing;
    if (c.mode == Mode::Mida) return c.gamma <= 0.0 || c.midaBlend == MidaBlend::Post;
    return c.mode == Mode::Dvr || c.mode == Mode::Ibatm;
}

constexpr size_t kMaxMeasures = 64;  // BatchKernel's saturation sets are 64-bit masks

/// The registry name and resolved parameters (Measure::toString) name what a measure
/// computes; equal keys are one δ stream.
std::string measureKey(const Measure& m) { return m.info().name + "\n" + m.toString(); }

double msSince(std::chrono::steady_clock::time_point start)
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

/// Renders that shared a walk, rendered into out[index[j]].
class SharedWalk {
public:
    SharedWalk(Volume& volume, const std::vector<RenderSettings>& settings, const std::vector<size_t>& index)
        : mVolume(volume), mSettings(settings), mIndex(index)
    {
    }

    BatchWalk render(std::vector<RenderResult>& out)
    {
        const auto bindStart = std::chrono::steady_clock::now();
        collectMeasures();
        const double bindMs = msSince(bindStart);
        makeMembers();
        const RenderSettings& first = mSettings[mIndex.front()];
        mWalk = first;
        auto& comp = mWalk.compositing;
        comp.mode = mAnyMida ? Mode::Mida : mMeasures.empty() ? Mode::Dvr : Mode::Ibatm;
        comp.measures = mMeasures;
        comp.gamma = 0;
        const Preparation prep = prepareVolume(mVolume, mInputs, mWalk.skipping);
        // The cells for what the whole batch samples, transparent where every member's is.
        std::optional<SkipCells> skipCells =
            skipCellsFor(mVolume, mWalk.skipping, comp.mode, mTransfers.front(), mInputs);
        if (skipCells)
            for (size_t t = 1; t < mTransfers.size(); ++t) skipCells->alsoTransparentUnder(mTransfers[t]);
        const SkipCells* cells = skipCells ? &*skipCells : nullptr;
        // Saturation bounds come from the macro cells, which a walk without skipping lacks.
        for (BatchMember& b : mMembers) b.terminateSaturated = b.terminateSaturated && cells;
        const auto camera = makeCamera(mWalk.camera, mWalk.sampling, mVolume.geometry());
        Tiles tiles = renderTiles(*camera, cells);
        const size_t k = mMembers.size();
        BatchWalk walk;
        walk.members.resize(k);
        walk.renderMs = tiles.stats.renderMs;
        walk.samplesEvaluated = tiles.stats.samplesEvaluated;
        for (size_t j = 0; j < k; ++j) {
            const size_t i = mIndex[mOrder[j]];
            walk.members[j] = i;
            RenderResult& r = out[i];
            r.image = std::move(tiles.images[j]);
            r.stats = tiles.stats;
            r.stats.renderMs = tiles.stats.renderMs / double(k);
            r.stats.gradientMs = prep.gradientMs / double(k);
            r.stats.skipGridMs = prep.skipGridMs / double(k);
            r.stats.bindMs = bindMs / double(k);
        }
        std::sort(walk.members.begin(), walk.members.end());
        return walk;
    }

private:
    /// The union of the ibatm members' measures, bound, in canonical order.
    void collectMeasures()
    {
        std::vector<std::string> keys;
        std::vector<ActiveMeasure> found;
        for (const size_t i : mIndex) {
            const RenderSettings& s = mSettings[i];
            mAnyMida |= s.compositing.mode == Mode::Mida;
            if (s.compositing.mode != Mode::Ibatm) continue;
            for (const auto& m : s.compositing.measures) {
                const std::string key = measureKey(*m.measure);
                if (std::find(keys.begin(), keys.end(), key) != keys.end()) continue;
                ActiveMeasure a{m.measure, 1.0, true};
                if (!m.bound)
                    if (auto bound = m.measure->bind(mVolume)) a.measure = std::move(bound);
                keys.push_back(key);
                found.push_back(std::move(a));
            }
        }
        mMeasures = canonicalOrder(found);
        for (const auto& m : mMeasures) mKeys.push_back(measureKey(*m.measure));
    }

    int measureIndex(const Measure& m) const
    {
        return int(std::find(mKeys.begin(), mKeys.end(), measureKey(m)) - mKeys.begin());
    }

    /// One BatchMember per render, members with equal terms next to each other.
    void makeMembers()
    {
        std::vector<BatchMember> members;
        for (const size_t i : mIndex) {
            const RenderSettings& s = mSettings[i];
            const auto& comp = s.compositing;
            BatchMember b;
            b.transfer = transferIndex(s.transfer);
            b.maxColour = maxColour(s);
            b.mida = comp.mode == Mode::Mida;
            if (comp.mode == Mode::Ibatm) {
                for (const auto& m : canonicalOrder(comp.measures)) {
                    b.terms.push_back(measureIndex(*m.measure));
                    // As RayKernel rounds them: FLT_MAX already saturates β wherever δ > 0.
                    b.weights.push_back(float(std::min(m.weight, double(std::numeric_limits<float>::max()))));
                }
            }
            if (b.mida) {
                b.midaScale = 1.0f + std::min(float(comp.gamma), 0.0f);
                b.gamma = comp.gamma > 0.0 ? float(comp.gamma) : 0.0f;  // post blend (batchable)
            }
            const bool measures = comp.mode == Mode::Ibatm && !comp.measures.empty();
            b.terminate = s.skipping && (comp.mode == Mode::Dvr || (comp.mode == Mode::Ibatm && !measures));
            b.terminateSaturated = s.skipping && measures;
            mInputs |= requiredInputs(s);
            members.push_back(std::move(b));
        }
        mOrder.resize(members.size());
        std::iota(mOrder.begin(), mOrder.end(), size_t(0));
        std::stable_sort(mOrder.begin(), mOrder.end(), [&](size_t a, size_t b) {
            const BatchMember &x = members[a], &y = members[b];
            if (x.transfer != y.transfer) return x.transfer < y.transfer;
            if (x.mida != y.mida) return y.mida;
            return x.terms < y.terms;
        });
        for (const size_t j : mOrder) mMembers.push_back(members[j]);
    }

    int transferIndex(const TransferFunction& tf)
    {
        for (size_t t = 0; t < mTransfers.size(); ++t)
            if (sameTransfer(mTransfers[t], tf)) return int(t);
        mTransfers.push_back(tf);
        return int(mTransfers.size()) - 1;
    }

    /// RayKernel's bound on any source colour, for exact early termination.
    static float maxColour(const RenderSettings& s)
    {
        double bound = 1.0;
        for (const auto& p : s.transfer.points) bound = std::max({bound, p[1], p[2], p[3]});
        if (s.shading.enabled) bound = bound * (s.shading.ambient + s.shading.diffuse) + s.shading.specular;
        return float(bound);
    }

    struct Tiles {
        std::vector<Image> images;
        RenderStats stats;
    };

    /// renderTiles (tile_scheduler.h) for K images: tiles over every thread, one kernel
    /// per tile, square blocks of pixels marched together.
    Tiles renderTiles(const Camera& camera, const SkipCells* cells)
    {
        const int w = camera.width(), h = camera.height();
        Tiles t;
        t.images.resize(mMembers.size());
        std::vector<float*> images;
        for (Image& image : t.images) {
            image.width = w, image.height = h, image.channels = 4;
            image.pixels.assign(size_t(w) * size_t(h) * 4, 0.0f);
            images.push_back(image.pixels.data());
        }
        const VolumeGeometry& geom = mVolume.geometry();
        const MacroGrid* macro = mVolume.macro.get();
        tbb::combinable<int64_t> rays, nominal, evaluated;
        const int tile = std::max(1, mWalk.tileSize);
        const int threads = threadCount(mWalk);
        const auto start = std::chrono::steady_clock::now();
        auto run = [&](auto makeKernel) {
            tbb::task_arena arena(threads);
            arena.execute([&] {
                tbb::parallel_for(
                    tbb::blocked_range2d<int>(0, h, tile, 0, w, tile),
                    [&](const tbb::blocked_range2d<int>& r) {
                        if (mWalk.cancel.raised()) return;  // superseded: the caller discards the images
                        auto kernel = makeKernel();
                        constexpr int kPacket = decltype(kernel)::kPacket;
                        constexpr int kSide = kPacketSide<kPacket>;
                        int64_t nRays = 0, nNominal = 0, nEvaluated = 0;
                        for (int y0 = r.rows().begin(); y0 < r.rows().end(); y0 += kSide)
                            for (int x0 = r.cols().begin(); x0 < r.cols().end(); x0 += kSide) {
                                RaySamples packet[kPacket];
                                size_t pixel[kPacket];
                                int n = 0;
                                for (int y = y0; y < std::min(y0 + kSide, r.rows().end()); ++y)
                                    for (int x = x0; x < std::min(x0 + kSide, r.cols().end()); ++x, ++n) {
                                        packet[n] = camera.ray(x, y);
                                        pixel[n] = (size_t(y) * size_t(w) + size_t(x)) * 4;
                                        if (packet[n].count > 0) ++nRays, nNominal += packet[n].count;
                                    }
                                nEvaluated += kernel.renderPacket(packet, n, pixel, images.data());
                            }
                        rays.local() += nRays;
                        nominal.local() += nNominal;
                        evaluated.local() += nEvaluated;
                    },
                    tbb::simple_partitioner());
            });
        };
        if (mVolume.dense) {
            const DenseSampler sampler(*mVolume.dense);
            run([&] {
                return BatchKernel<DenseSampler>(mWalk, mInputs, mMembers, mTransfers, sampler, geom, macro, cells);
            });
        } else {
            // One VDB sampler (with its own value accessors) per tile, hence per thread.
            run([&] {
                return BatchKernel<VdbField::Sampler>(mWalk, mInputs, mMembers, mTransfers, mVolume.vdb->sampler(), geom,
                                                      macro, cells);
            });
        }
        t.stats.renderMs = msSince(start);
        t.stats.threads = threads;
        t.stats.width = w;
        t.stats.height = h;
        t.stats.rays = rays.combine(std::plus<>());
        t.stats.samplesNominal = nominal.combine(std::plus<>());
        t.stats.samplesEvaluated = evaluated.combine(std::plus<>());
        return t;
    }

    Volume& mVolume;
    const std::vector<RenderSettings>& mSettings;
    const std::vector<size_t>& mIndex;
    std::vector<ActiveMeasure> mMeasures;  // the union, bound, canonical order
    std::vector<std::string> mKeys;        // measureKey of each
    std::vector<BatchMember> mMembers;     // in mOrder
    std::vector<TransferFunction> mTransfers;  // the members' distinct ones
    std::vector<size_t> mOrder;            // member j is the render mIndex[mOrder[j]]
    bool mAnyMida = false;
    uint32_t mInputs = kNeedValue;
    RenderSettings mWalk;
};

}  // namespace

bool sharesWalk(const RenderSettings& a, const RenderSettings& b)
{
    // float64 renders stay the reference path, one sample at a time.
    if (a.precision != Precision::Float || b.precision != Precision::Float) return false;
    if (!batchable(a) || !batchable(b)) return false;
    if (a.skipping != b.skipping) return false;
    if (!sameCamera(a.camera, b.camera) || !sameSampling(a.sampling, b.sampling)) return false;
    if (!sameShading(a.shading, b.shading)) return false;
    // A render that needs gradients samples s from the packed layout, one that does not
    // from the native voxels; the two agree to ulps only, so they do not share samples.
    if ((requiredInputs(a) & kNeedGradient) != (requiredInputs(b) & kNeedGradient)) return false;
    // mida never skips: with skipping on, a walk shared with dvr or ibatm would cost them theirs.
    const bool midaA = a.compositing.mode == Mode::Mida, midaB = b.compositing.mode == Mode::Mida;
    return midaA == midaB || !a.skipping;
}

std::vector<RenderResult> renderBatch(Volume& volume, const std::vector<RenderSettings>& settings)
{
    return renderBatch(volume, settings, nullptr);
}

std::vector<RenderResult> renderBatch(Volume& volume, const std::vector<RenderSettings>& settings,
                                      std::vector<BatchWalk>* walks, size_t membersPerWalk)
{
    membersPerWalk = std::max<size_t>(1, membersPerWalk);
    std::vector<RenderResult> out(settings.size());
    struct Group {
        std::vector<size_t> index;
        std::vector<std::string> measures;  // the union's keys
    };
    std::vector<Group> groups;
    for (size_t i = 0; i < settings.size(); ++i) {
        std::vector<std::string> keys;
        if (settings[i].compositing.mode == Mode::Ibatm)
            for (const auto& m : settings[i].compositing.measures) keys.push_back(measureKey(*m.measure));
        auto fits = [&](const Group& g) {
            if (g.index.size() >= membersPerWalk || !sharesWalk(settings[g.index.front()], settings[i])) return false;
            size_t added = 0;  // BatchKernel holds up to kMaxMeasures δ streams
            for (const auto& k : keys) added += std::find(g.measures.begin(), g.measures.end(), k) == g.measures.end();
            return g.measures.size() + added <= kMaxMeasures && keys.size() <= kMaxMeasures;
        };
        auto g = std::find_if(groups.begin(), groups.end(), fits);
        if (g == groups.end()) g = groups.insert(groups.end(), Group{});
        g->index.push_back(i);
        for (auto& k : keys)
            if (std::find(g->measures.begin(), g->measures.end(), k) == g->measures.end()) g->measures.push_back(k);
    }
    for (const Group& group : groups) {
        const auto& g = group.index;
        if (g.size() == 1) {  // the separate render's own path
            RenderResult& r = out[g.front()];
            r = render(volume, settings[g.front()]);
            if (walks) walks->push_back({{g.front()}, r.stats.renderMs, r.stats.samplesEvaluated});
            continue;
        }
        SharedWalk walk(volume, settings, g);
        BatchWalk w = walk.render(out);
        if (walks) walks->push_back(std::move(w));
    }
    return out;
}

}  // namespace ibatm
