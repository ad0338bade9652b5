/// @file stencil_bounds.cpp
#include "core/stencil_bounds.h"

#include "core/native_voxels.h"
#include "core/volume.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace ibatm {

std::vector<float> cellGradientBounds(const DenseField& field, const std::array<int64_t, 3>& cells, int cell)
{
    const auto d = field.geometry().dims;
    const auto h = field.geometry().spacing;
    const double lo = field.stats().windowLo, hi = field.stats().windowHi;
    const double inv = field.gradientMax() > 0 ? 1.0 / field.gradientMax() : 0.0;
    std::vector<float> bound(size_t(cells[0] * cells[1] * cells[2]), 0.0f);
    // The cells along an axis whose voxel range [cell·c − 1, cell·c + cell + 1] holds i.
    auto span = [&](int a, int64_t i, int64_t& c0, int64_t& c1) {
        c0 = std::max<int64_t>(0, (i - cell - 1 + cell - 1) / cell);
        if (i - cell - 1 < 0) c0 = 0;
        c1 = std::min<int64_t>(cells[a] - 1, (i + 1) / cell);
    };
    // numpy.gradient(edge_order=1) along one axis, from s at offsets −1, 0, +1.
    auto component = [](int64_t c, int64_t n, double step, double sm, double s0, double sp) {
        if (n == 1) return 0.0;
        if (c == 0) return (sp - s0) / step;
        if (c == n - 1) return (s0 - sm) / step;
        return (sp - sm) / (2.0 * step);
    };
    withNativeVoxels(field.raw(), [&](const auto* v) {
        const size_t slab = size_t(d[0] * d[1]);
        // One row of cells along z per task: the cells it writes are its own.
        tbb::parallel_for(int64_t(0), cells[2], [&](int64_t cz) {
            const int64_t k0 = std::max<int64_t>(0, cz * cell - 1), k1 = std::min<int64_t>(d[2] - 1, (cz + 1) * cell + 1);
            std::vector<double> ring[3];
            auto normalised = [&](int64_t k, std::vector<double>& out) {
                out.resize(slab);
                const auto* p = v + size_t(k) * slab;
                for (size_t i = 0; i < slab; ++i) out[i] = normaliseValue(double(p[i]), lo, hi);
            };
            for (int64_t k = k0; k <= k1; ++k) {
                // ring[(k + 1) % 3] holds slab k + 1 (clamped), ring[k % 3] slab k, ring[(k + 2) % 3] slab k − 1.
                if (k == k0) {
                    normalised(std::max<int64_t>(k - 1, 0), ring[(k + 2) % 3]);
                    normalised(k, ring[k % 3]);
                }
                normalised(std::min(k + 1, d[2] - 1), ring[(k + 1) % 3]);
                const std::vector<double>&sm = ring[(k + 2) % 3], &s0 = ring[k % 3], &sp = ring[(k + 1) % 3];
                for (int64_t j = 0; j < d[1]; ++j) {
                    int64_t y0, y1;
                    span(1, j, y0, y1);
                    const size_t row = size_t(j * d[0]);
                    const size_t up = size_t(std::min(j + 1, d[1] - 1) * d[0]), down = size_t(std::max<int64_t>(j - 1, 0) * d[0]);
                    for (int64_t i = 0; i < d[0]; ++i) {
                        const size_t at = row + size_t(i);
                        const size_t ip = row + size_t(std::min(i + 1, d[0] - 1)), im = row + size_t(std::max<int64_t>(i - 1, 0));
                        const double gx = component(i, d[0], h[0], s0[im], s0[at], s0[ip]);
                        const double gy = component(j, d[1], h[1], s0[down + size_t(i)], s0[at], s0[up + size_t(i)]);
                        const double gz = component(k, d[2], h[2], sm[at], s0[at], sp[at]);
                        // The packed layout's components, and the macro grid's magnitude of them.
                        const float x = float(double(float(gx)) * inv), y = float(double(float(gy)) * inv),
                                    z = float(double(float(gz)) * inv);
                        const float g = std::sqrt(x * x + y * y + z * z);
                        int64_t x0, x1;
                        span(0, i, x0, x1);
                        for (int64_t cy = y0; cy <= y1; ++cy)
                            for (int64_t cx = x0; cx <= x1; ++cx) {
                                float& b = bound[size_t(cx + cells[0] * (cy + cells[1] * cz))];
                                b = std::max(b, g);
                            }
                    }
                }
            }
        });
    });
    return bound;
}

}  // namespace ibatm
