/// @file shared_walk.cpp
/// @brief SharedWalk: one BatchKernel walk of the rays for a group of renders, into
/// their images (renderBatch) or, for one render, into its runs (recordRuns).
#include "core/shared_walk.h"

#include "core/batch_kernel.h"
#include "core/dense_sampler.h"
#include "core/render_setup.h"
#include "core/tile_scheduler.h"
#include "core/vdb_field.h"

#include <tbb/blocked_range2d.h>
#include <tbb/combinable.h>
#include <tbb/concurrent_vector.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <iterator>
#include <limits>
#include <numeric>
#include <optional>
#include <type_traits>

namespace ibatm {

namespace {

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
        const Setup setup = prepareWalk();
        const auto camera = makeCamera(mWalk.camera, mWalk.sampling, mVolume.geometry());
        Tiles tiles = renderTiles(*camera, setup.cells());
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
            r.stats.gradientMs = setup.prep.gradientMs / double(k);
            r.stats.skipGridMs = setup.prep.skipGridMs / double(k);
            r.stats.bindMs = setup.bindMs / double(k);
        }
        std::sort(walk.members.begin(), walk.members.end());
        return walk;
    }

    /// The recorder's walk of the one render in the index.
    RecordedRuns record(uint64_t maxBytes)
    {
        const Setup setup = prepareWalk();
        const auto camera = makeCamera(mWalk.camera, mWalk.sampling, mVolume.geometry());
        RecordedRuns rec;
        rec.measures = mMeasures;
        rec.channels = mTransfers.front().isRamp() ? 1 : 3;
        static_assert(kMaxPacket == RecordedRuns::kLanes);
        tbb::concurrent_vector<RecordedRuns::Packet> packets;
        std::atomic<uint64_t> bytes{0};
        std::atomic<bool> full{false};
        rec.stats = walkTiles(*camera, setup.cells(), [&] { return full.load(std::memory_order_relaxed); },
                              [&](auto& kernel, const RaySamples* rays, int n, const size_t* pixel) {
                                  RecordedRuns::Packet p;
                                  p.rays = n;
                                  for (int r = 0; r < n; ++r) p.pixel[r] = uint32_t(pixel[r]);
                                  const int64_t evaluated = kernel.recordPacket(rays, n, p.runs);
                                  if ((bytes += p.runs.size() * sizeof(float)) > maxBytes) full = true;
                                  packets.push_back(std::move(p));
                                  return evaluated;
                              });
        rec.stats.gradientMs = setup.prep.gradientMs;
        rec.stats.skipGridMs = setup.prep.skipGridMs;
        rec.stats.bindMs = setup.bindMs;
        rec.complete = !full && !mWalk.cancel.raised();
        rec.packets.assign(std::make_move_iterator(packets.begin()), std::make_move_iterator(packets.end()));
        return rec;
    }

private:
    struct Setup {
        Preparation prep;
        double bindMs = 0;
        std::optional<SkipCells> skipCells;
        const SkipCells* cells() const { return skipCells ? &*skipCells : nullptr; }
    };

    /// The walk's measures, members and settings; the volume's gradients and cells.
    Setup prepareWalk()
    {
        Setup setup;
        const auto bindStart = std::chrono::steady_clock::now();
        collectMeasures();
        setup.bindMs = msSince(bindStart);
        makeMembers();
        const RenderSettings& first = mSettings[mIndex.front()];
        mWalk = first;
        auto& comp = mWalk.compositing;
        comp.mode = mAnyMida ? Mode::Mida : mMeasures.empty() ? Mode::Dvr : Mode::Ibatm;
        comp.measures = mMeasures;
        comp.gamma = 0;
        setup.prep = prepareVolume(mVolume, mInputs, mWalk.skipping);
        // The cells for what the whole batch samples, transparent where every member's is.
        setup.skipCells = skipCellsFor(mVolume, mWalk.skipping, comp.mode, mTransfers.front(), mInputs);
        if (setup.skipCells)
            for (size_t t = 1; t < mTransfers.size(); ++t) setup.skipCells->alsoTransparentUnder(mTransfers[t]);
        // Saturation bounds come from the macro cells, which a walk without skipping lacks.
        for (BatchMember& b : mMembers) b.terminateSaturated = b.terminateSaturated && setup.cells();
        return setup;
    }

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

    /// renderTiles (tile_scheduler.h) for K images.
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
        t.stats = walkTiles(camera, cells, [] { return false; },
                            [&](auto& kernel, const RaySamples* packet, int n, const size_t* pixel) {
                                size_t rgba[kMaxPacket];
                                for (int r = 0; r < n; ++r) rgba[r] = pixel[r] * 4;
                                return kernel.renderPacket(packet, n, rgba, images.data());
                            });
        return t;
    }

    static constexpr int kMaxPacket = BatchKernel<DenseSampler>::kPacket;

    /// Tiles over every thread, one kernel per tile, square blocks of pixels marched
    /// together: onPacket(kernel, rays, n, pixels) walks each block (pixel = y·width + x)
    /// and returns its samples evaluated. Tiles not begun once `stop()` are skipped.
    template <class Stop, class OnPacket>
    RenderStats walkTiles(const Camera& camera, const SkipCells* cells, Stop stop, OnPacket onPacket)
    {
        const int w = camera.width(), h = camera.height();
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
                        if (mWalk.cancel.raised() || stop()) return;  // the caller discards the images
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
                                        pixel[n] = size_t(y) * size_t(w) + size_t(x);
                                        if (packet[n].count > 0) ++nRays, nNominal += packet[n].count;
                                    }
                                nEvaluated += onPacket(kernel, packet, n, pixel);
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
        RenderStats stats;
        stats.renderMs = msSince(start);
        stats.threads = threads;
        stats.width = w;
        stats.height = h;
        stats.rays = rays.combine(std::plus<>());
        stats.samplesNominal = nominal.combine(std::plus<>());
        stats.samplesEvaluated = evaluated.combine(std::plus<>());
        return stats;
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

std::string measureKey(const Measure& m) { return m.info().name + "\n" + m.toString(); }

bool sameTransfer(const TransferFunction& a, const TransferFunction& b)
{
    return a.points == b.points && a.opacityScale == b.opacityScale && a.intensityLo == b.intensityLo &&
           a.intensityHi == b.intensityHi && a.gradientLo == b.gradientLo && a.gradientHi == b.gradientHi;
}

BatchWalk renderSharedWalk(Volume& volume, const std::vector<RenderSettings>& settings,
                           const std::vector<size_t>& index, std::vector<RenderResult>& out)
{
    return SharedWalk(volume, settings, index).render(out);
}

RecordedRuns recordRuns(Volume& volume, const RenderSettings& settings, uint64_t maxBytes)
{
    const std::vector<RenderSettings> one{settings};
    const std::vector<size_t> index{0};
    return SharedWalk(volume, one, index).record(maxBytes);
}

}  // namespace ibatm
