/// @file tile_scheduler.h
/// @brief Runs a per-ray kernel over image tiles on every thread.
///
/// Each pixel is computed independently by one kernel and nothing is reduced across
/// pixels in floating point, so the image does not depend on the thread count or the
/// tile size (tested in tests/property/determinism_test.cpp).
#pragma once

#include "core/camera.h"
#include "core/renderer.h"

#include <tbb/blocked_range2d.h>
#include <tbb/combinable.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <functional>

namespace ibatm {

inline int threadCount(const RenderSettings& settings)
{
    return settings.threads > 0 ? settings.threads : tbb::info::default_concurrency();
}

/// The side of the square pixel block a packet of n rays covers.
template <int n>
inline constexpr int kPacketSide = n >= 16 ? 4 : n >= 4 ? 2 : 1;

/// `makeKernel()` makes one kernel per tile; `kernel.renderPacket(rays, n, out)` (or
/// `kernel.renderRay(ray, out[4])`) returns the samples it evaluated. A raised
/// settings.cancel skips the tiles not yet begun (the image is then incomplete).
template <class MakeKernel>
inline RenderResult renderTiles(const Camera& camera, const RenderSettings& settings, MakeKernel makeKernel)
{
    RenderResult result;
    const int w = camera.width(), h = camera.height();
    result.image.width = w;
    result.image.height = h;
    result.image.channels = 4;
    result.image.pixels.assign(size_t(w) * size_t(h) * 4, 0.0f);
    tbb::combinable<int64_t> rays, nominal, evaluated;
    const int tile = std::max(1, settings.tileSize);
    const int threads = threadCount(settings);
    const auto start = std::chrono::steady_clock::now();
    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range2d<int>(0, h, tile, 0, w, tile),
            [&](const tbb::blocked_range2d<int>& r) {
                if (settings.cancel.raised()) return;  // superseded: the caller discards the image
                auto kernel = makeKernel();
                int64_t nRays = 0, nNominal = 0, nEvaluated = 0;
                auto pixel = [&](int x, int y) { return &result.image.pixels[(size_t(y) * size_t(w) + size_t(x)) * 4]; };
                if constexpr (requires { kernel.renderPacket(nullptr, 0, nullptr); }) {
                    // Square blocks of pixels march together (render_kernel.h): their rays
                    // stay closer in the volume than a row's, so the gathers hit cache.
                    constexpr int kPacket = decltype(kernel)::kPacket;
                    constexpr int kSide = kPacketSide<kPacket>;
                    for (int y0 = r.rows().begin(); y0 < r.rows().end(); y0 += kSide)
                        for (int x0 = r.cols().begin(); x0 < r.cols().end(); x0 += kSide) {
                            RaySamples packet[kPacket];
                            float* out[kPacket];
                            int n = 0;
                            for (int y = y0; y < std::min(y0 + kSide, r.rows().end()); ++y)
                                for (int x = x0; x < std::min(x0 + kSide, r.cols().end()); ++x, ++n) {
                                    packet[n] = camera.ray(x, y);
                                    out[n] = pixel(x, y);
                                    if (packet[n].count > 0) ++nRays, nNominal += packet[n].count;
                                }
                            nEvaluated += kernel.renderPacket(packet, n, out);
                        }
                } else {
                    for (int y = r.rows().begin(); y < r.rows().end(); ++y)
                        for (int x = r.cols().begin(); x < r.cols().end(); ++x) {
                            const RaySamples ray = camera.ray(x, y);
                            nEvaluated += kernel.renderRay(ray, pixel(x, y));
                            if (ray.count > 0) ++nRays, nNominal += ray.count;
                        }
                }
                rays.local() += nRays;
                nominal.local() += nNominal;
                evaluated.local() += nEvaluated;
            },
            tbb::simple_partitioner());
    });
    const auto end = std::chrono::steady_clock::now();
    result.stats.renderMs = std::chrono::duration<double, std::milli>(end - start).count();
    result.stats.threads = threads;
    result.stats.width = w;
    result.stats.height = h;
    result.stats.rays = rays.combine(std::plus<>());
    result.stats.samplesNominal = nominal.combine(std::plus<>());
    result.stats.samplesEvaluated = evaluated.combine(std::plus<>());
    return result;
}

}  // namespace ibatm
