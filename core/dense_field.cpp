/// @file dense_field.cpp
/// @brief DenseField: value normalisation (SPEC §1) and voxel gradients (SPEC §2).
#include "core/errors.h"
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

/// Calls f(i, value) for every voxel, with the type switch hoisted out of the loop.
template <class T, class F>
void forEachTyped(const RawGrid& g, size_t begin, size_t end, F&& f)
{
    const std::byte* p = g.data.data();
    for (size_t i = begin; i < end; ++i) {
        T v;
        std::memcpy(&v, p + i * sizeof(T), sizeof(T));
        f(i, double(v));
    }
}

template <class F>
void forEachValue(const RawGrid& g, size_t begin, size_t end, F&& f)
{
    switch (g.type) {
    case VoxelType::UInt8: forEachTyped<uint8_t>(g, begin, end, f); break;
    case VoxelType::UInt16: forEachTyped<uint16_t>(g, begin, end, f); break;
    case VoxelType::Int16: forEachTyped<int16_t>(g, begin, end, f); break;
    case VoxelType::Float32: forEachTyped<float>(g, begin, end, f); break;
    case VoxelType::Float64: forEachTyped<double>(g, begin, end, f); break;
    }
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

/// Writes ∇s (double, stored as float) for every voxel and returns G = max |∇s|. s is
/// normalised from the native values in double; the voxel type is a template
/// parameter so the inner loop has no type switch.
template <class T>
double gradientPass(const RawGrid& g, double lo, double hi, std::vector<float>& grad)
{
    const auto d = g.dims;
    const auto h = g.spacing;
    const std::byte* p = g.data.data();
    auto s = [&](int64_t i, int64_t j, int64_t k) {
        T v;
        std::memcpy(&v, p + g.linearIndex(i, j, k) * sizeof(T), sizeof(T));
        return normaliseValue(double(v), lo, hi);
    };
    // Each voxel is computed alone and G is a max, so the result ignores the thread count.
    return tbb::parallel_reduce(
        tbb::blocked_range<int64_t>(0, d[2]), 0.0,
        [&](const tbb::blocked_range<int64_t>& r, double m) {
            for (int64_t k = r.begin(); k != r.end(); ++k)
                for (int64_t j = 0; j < d[1]; ++j)
                    for (int64_t i = 0; i < d[0]; ++i) {
                        const double gx = component(i, d[0], h[0], [&](int64_t o) { return s(i + o, j, k); });
                        const double gy = component(j, d[1], h[1], [&](int64_t o) { return s(i, j + o, k); });
                        const double gz = component(k, d[2], h[2], [&](int64_t o) { return s(i, j, k + o); });
                        float* out = grad.data() + 3 * g.linearIndex(i, j, k);
                        out[0] = float(gx);
                        out[1] = float(gy);
                        out[2] = float(gz);
                        m = std::max(m, std::sqrt(gx * gx + gy * gy + gz * gz));
                    }
            return m;
        },
        [](double a, double b) { return std::max(a, b); });
}

}  // namespace

DenseField::DenseField(std::shared_ptr<const RawGrid> raw, std::optional<std::array<double, 2>> window)
    : mRaw(std::move(raw))
{
    if (!mRaw) throw ValueError("DenseField: no voxel grid given");
    for (int a = 0; a < 3; ++a)
        if (mRaw->dims[a] < 1) throw ValueError("DenseField: dims must be positive");
    const size_t n = mRaw->voxelCount();
    if (mRaw->data.size() != n * voxelTypeSize(mRaw->type))
        throw ValueError("DenseField: the grid holds " + std::to_string(mRaw->data.size()) +
                         " bytes, its dims and type need " + std::to_string(n * voxelTypeSize(mRaw->type)));

    mGeom.dims = mRaw->dims;
    mGeom.spacing = mRaw->spacing;
    mGeom.origin = mRaw->origin;

    // --- data range over finite voxels (SPEC §1) --------------------------------------
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    size_t nonFinite = 0;
    forEachValue(*mRaw, 0, n, [&](size_t, double v) {
        if (!std::isfinite(v)) {
            ++nonFinite;
            return;
        }
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    });
    if (nonFinite == n) lo = hi = 0;  // nothing finite: an empty range, s = 0
    mStats.dataMin = lo;
    mStats.dataMax = hi;
    mStats.nonFinite = nonFinite;
    mStats.voxels = n;
    if (window) {
        const auto [wlo, whi] = *window;
        if (!(std::isfinite(wlo) && std::isfinite(whi) && wlo < whi))
            throw ValueError("DenseField: window [" + std::to_string(wlo) + ", " + std::to_string(whi) +
                             "] must be finite with lo < hi");
        mStats.windowLo = wlo;
        mStats.windowHi = whi;
        mStats.windowFromData = false;
    } else {
        mStats.windowLo = lo;
        mStats.windowHi = hi;
        mStats.windowFromData = true;
    }

    // --- normalised values -------------------------------------------------------------
    mValues.resize(n);
    const double wlo = mStats.windowLo, whi = mStats.windowHi;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
        forEachValue(*mRaw, r.begin(), r.end(),
                     [&](size_t i, double v) { mValues[i] = float(normaliseValue(v, wlo, whi)); });
    });
}

void DenseField::computeGradients()
{
    if (hasGradients()) return;
    std::vector<float> grad(3 * mRaw->voxelCount());

    // --- ∇s in double from the native values, and G = max |∇s| -------------------------
    const double lo = mStats.windowLo, hi = mStats.windowHi;
    double gMax = 0;
    switch (mRaw->type) {
    case VoxelType::UInt8: gMax = gradientPass<uint8_t>(*mRaw, lo, hi, grad); break;
    case VoxelType::UInt16: gMax = gradientPass<uint16_t>(*mRaw, lo, hi, grad); break;
    case VoxelType::Int16: gMax = gradientPass<int16_t>(*mRaw, lo, hi, grad); break;
    case VoxelType::Float32: gMax = gradientPass<float>(*mRaw, lo, hi, grad); break;
    case VoxelType::Float64: gMax = gradientPass<double>(*mRaw, lo, hi, grad); break;
    }

    // --- pack {s, ∇s/G} per voxel (G = 0: every vector is already 0) -------------------
    const double inv = gMax > 0 ? 1.0 / gMax : 0.0;
    const auto& d = mGeom.dims;
    const std::array<int64_t, 3> pitch = packedStridesFor(d);
    // One record past the last voxel: the sampler's 8-wide loads read voxel x + 1 even
    // where the x axis has a single voxel (and then ignore it).
    VoxelArray packed(size_t(4 * (pitch[2] * (d[2] - 1) + pitch[1] * (d[1] - 1) + d[0] + 1)), 0.0f);
    tbb::parallel_for(tbb::blocked_range<int64_t>(0, d[1] * d[2], 64), [&](const tbb::blocked_range<int64_t>& rows) {
        for (int64_t row = rows.begin(); row != rows.end(); ++row) {
            const int64_t j = row % d[1], k = row / d[1];
            for (int64_t i = 0; i < d[0]; ++i) {
                const size_t v = size_t(i + d[0] * row);
                float* rec = &packed[size_t(4 * (i + j * pitch[1] + k * pitch[2]))];
                rec[0] = mValues[v];
                for (int c = 0; c < 3; ++c) rec[1 + c] = float(double(grad[3 * v + size_t(c)]) * inv);
            }
        }
    });
    mGradientMax = gMax;
    mPackedStrides = pitch;
    mValueGradients = std::move(packed);
}

std::array<int64_t, 3> packedStridesFor(const std::array<int64_t, 3>& dims)
{
    constexpr int64_t kLine = 4;  // records per 64-byte cache line
    int64_t row = dims[0];
    if (row >= 64) {
        row = (row + kLine - 1) / kLine * kLine;
        if ((row / kLine) % 2 == 0) row += kLine;
    }
    int64_t slab = row * dims[1];
    if (slab * 16 >= (int64_t(64) << 10)) {
        int64_t lines = (slab + kLine - 1) / kLine;
        lines += ((8 - lines % 64) % 64 + 64) % 64;
        slab = lines * kLine;
    }
    return {1, row, slab};
}

}  // namespace ibatm
