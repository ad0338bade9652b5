/// @file voxel_passes.cpp
/// @brief The streaming passes over a dense volume's native voxels.
#include "core/voxel_passes.h"

#include "core/volume.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace ibatm {

namespace {

/// Calls f(type tag) with the grid's voxel type as a value of that type.
template <class F>
void dispatchType(VoxelType t, F&& f)
{
    switch (t) {
    case VoxelType::UInt8: f(uint8_t{}); break;
    case VoxelType::UInt16: f(uint16_t{}); break;
    case VoxelType::Int16: f(int16_t{}); break;
    case VoxelType::Float32: f(float{}); break;
    case VoxelType::Float64: f(double{}); break;
    }
}

template <class T>
inline double voxel(const std::byte* p, size_t i)
{
    T v;
    std::memcpy(&v, p + i * sizeof(T), sizeof(T));
    return double(v);
}

/// One component of numpy.gradient(s, *spacing, edge_order=1) at index c of an axis
/// with len voxels; sAt(o) is s at offset o along that axis.
template <class S>
inline double component(int64_t c, int64_t len, double step, S sAt)
{
    if (len == 1) return 0.0;
    if (c == 0) return (sAt(1) - sAt(0)) / step;
    if (c == len - 1) return (sAt(0) - sAt(-1)) / step;
    return (sAt(1) - sAt(-1)) / (2.0 * step);
}

/// Calls f(i, j, k, gx, gy, gz) for every voxel of slabs [k0, k1), ∇s in double.
template <class T, class F>
void forEachGradient(const RawGrid& g, double lo, double hi, int64_t k0, int64_t k1, F&& f)
{
    const auto d = g.dims;
    const auto h = g.spacing;
    const std::byte* p = g.data.data();
    auto s = [&](int64_t i, int64_t j, int64_t k) { return normaliseValue(voxel<T>(p, g.linearIndex(i, j, k)), lo, hi); };
    for (int64_t k = k0; k != k1; ++k)
        for (int64_t j = 0; j < d[1]; ++j)
            for (int64_t i = 0; i < d[0]; ++i) {
                const double gx = component(i, d[0], h[0], [&](int64_t o) { return s(i + o, j, k); });
                const double gy = component(j, d[1], h[1], [&](int64_t o) { return s(i, j + o, k); });
                const double gz = component(k, d[2], h[2], [&](int64_t o) { return s(i, j, k + o); });
                f(i, j, k, gx, gy, gz);
            }
}

}  // namespace

ValueRange scanValueRange(const RawGrid& grid)
{
    ValueRange r;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    const size_t n = grid.voxelCount();
    dispatchType(grid.type, [&](auto tag) {
        using T = decltype(tag);
        for (size_t i = 0; i < n; ++i) {
            const double v = voxel<T>(grid.data.data(), i);
            if (!std::isfinite(v)) {
                ++r.nonFinite;
                continue;
            }
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
    });
    if (r.nonFinite == n) lo = hi = 0;  // nothing finite: an empty range
    r.min = lo;
    r.max = hi;
    return r;
}

void normaliseValues(const RawGrid& grid, double lo, double hi, float* out)
{
    dispatchType(grid.type, [&](auto tag) {
        using T = decltype(tag);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, grid.voxelCount(), 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
            for (size_t i = r.begin(); i < r.end(); ++i) out[i] = float(normaliseValue(voxel<T>(grid.data.data(), i), lo, hi));
        });
    });
}

double gradientMax(const RawGrid& grid, double lo, double hi)
{
    double gMax = 0;
    dispatchType(grid.type, [&](auto tag) {
        using T = decltype(tag);
        // Each voxel is computed alone and G is a max, so the result ignores the thread count.
        gMax = tbb::parallel_reduce(
            tbb::blocked_range<int64_t>(0, grid.dims[2]), 0.0,
            [&](const tbb::blocked_range<int64_t>& r, double m) {
                forEachGradient<T>(grid, lo, hi, r.begin(), r.end(),
                                   [&](int64_t, int64_t, int64_t, double gx, double gy, double gz) {
                                       m = std::max(m, std::sqrt(gx * gx + gy * gy + gz * gz));
                                   });
                return m;
            },
            [](double a, double b) { return std::max(a, b); });
    });
    return gMax;
}

void packValueGradients(const RawGrid& grid, double lo, double hi, double gMax,
                        const std::array<int64_t, 3>& strides, float* out)
{
    const double inv = gMax > 0 ? 1.0 / gMax : 0.0;
    dispatchType(grid.type, [&](auto tag) {
        using T = decltype(tag);
        tbb::parallel_for(tbb::blocked_range<int64_t>(0, grid.dims[2]), [&](const tbb::blocked_range<int64_t>& r) {
            forEachGradient<T>(grid, lo, hi, r.begin(), r.end(),
                               [&](int64_t i, int64_t j, int64_t k, double gx, double gy, double gz) {
                                   float* rec = out + 4 * (i + j * strides[1] + k * strides[2]);
                                   rec[0] = float(normaliseValue(voxel<T>(grid.data.data(), grid.linearIndex(i, j, k)), lo, hi));
                                   // ∇s is stored as float before it is scaled (the layout's bits).
                                   rec[1] = float(double(float(gx)) * inv);
                                   rec[2] = float(double(float(gy)) * inv);
                                   rec[3] = float(double(float(gz)) * inv);
                               });
        });
    });
}

}  // namespace ibatm
