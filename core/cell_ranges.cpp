/// @file cell_ranges.cpp
/// @brief MacroGrid's fine cells from the native voxels (core/voxel_passes.h, cellRanges).
///
/// Rows are reduced element-wise over each cell's y span as they come, then over each
/// cell's x span into the one or two cell layers (along z) their slab belongs to, which
/// each task keeps for the slabs it walks and merges into the grid at its end. So every
/// voxel is read once, where visiting every cell with its apron reads it about twice.
/// (The order of the reductions does not change their bits: no NaN reaches them, and s
/// is never −0.)
#include "core/voxel_passes.h"
#include "core/voxel_rows.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace ibatm {

using namespace voxel_rows;

namespace {

int64_t cellCount(int64_t n, int cell) { return std::max<int64_t>(1, (n - 1 + cell - 1) / cell); }

/// The cells along an axis whose span holds index i, [first, last]: cell c spans
/// [c·cell − 1, c·cell + cell + 1], so (i − cell − 1)/cell ≤ c ≤ (i + 1)/cell.
std::pair<int64_t, int64_t> cellsHolding(int64_t i, int cell, int64_t cells)
{
    const int64_t first = i - cell - 1 <= 0 ? 0 : (i - 2) / cell;
    return {first, std::min<int64_t>(cells - 1, (i + 1) / cell)};
}

template <class A, class B>
void merge(A& a, const B& b)
{
    a.sMin = std::min(a.sMin, b.sMin);
    a.sMax = std::max(a.sMax, b.sMax);
    a.gMax = std::max(a.gMax, b.gMax);
}

/// lo = min(lo, s), hi = max(hi, s) and, with g, gm = max(gm, g), element-wise. Kept out
/// of line: inlined into reduceRow(), GCC 12 left these loops scalar (the packing pass
/// took 52–58 ms on one thread instead of 34).
template <class V>
[[gnu::noinline]] void reduceInto(V* __restrict lo, V* __restrict hi, V* __restrict gm, const V* __restrict s,
                                  const float* __restrict g, size_t n)
{
    if (g) {
        for (size_t i = 0; i < n; ++i) {
            lo[i] = std::min(lo[i], s[i]);
            hi[i] = std::max(hi[i], s[i]);
            gm[i] = std::max(gm[i], V(g[i]));
        }
    } else {
        for (size_t i = 0; i < n; ++i) {
            lo[i] = std::min(lo[i], s[i]);
            hi[i] = std::max(hi[i], s[i]);
        }
    }
}

CellRange emptyCell()
{
    constexpr float kInf = std::numeric_limits<float>::infinity();
    return {kInf, -kInf, 0.0f};
}

}  // namespace

namespace voxel_rows {

CellRangeRows::CellRangeRows(const std::array<int64_t, 3>& dims, int cell)
    : mDims(dims), mCell(cell)
{
    for (int a = 0; a < 3; ++a) mCells[size_t(a)] = cellCount(dims[size_t(a)], cell);
    mOut.assign(size_t(mCells[0] * mCells[1] * mCells[2]), emptyCell());
}

template <class V, class ToS>
void CellRangeRows::reduceRow(int64_t j, int64_t k, const V* s, const float* g, BandsOf<V>& bands, ToS toS)
{
    const size_t nx = size_t(mDims[0]);
    // Cells whose y spans overlap are in progress at once: at most ⌊(cell + 2)/cell⌋ + 1.
    const int64_t slots = (mCell + 2) / mCell + 1;
    bands.mRows.resize(3 * nx * size_t(slots));
    const int64_t cx = mCells[0];
    const size_t layer = size_t(cx * mCells[1]);
    const auto [y0, y1] = cellsHolding(j, mCell, mCells[1]);
    const auto [z0, z1] = cellsHolding(k, mCell, mCells[2]);
    if (bands.mLayers.empty()) bands.mFirstLayer = z0;
    if (bands.mLayers.size() < size_t(z1 - bands.mFirstLayer + 1) * layer)
        bands.mLayers.resize(size_t(z1 - bands.mFirstLayer + 1) * layer, emptyCell());
    for (int64_t y = y0; y <= y1; ++y) {
        V* lo = bands.mRows.data() + 3 * nx * size_t(y % slots);
        V* hi = lo + nx;
        V* gm = hi + nx;  // |∇s/G|², as V = float (unused without g)
        if (j == std::max<int64_t>(0, y * mCell - 1)) {  // the first row of the cells' y span
            std::copy(s, s + nx, lo);
            std::copy(s, s + nx, hi);
            if (g) std::copy(g, g + nx, gm);
        } else {
            reduceInto(lo, hi, g ? gm : nullptr, s, g, nx);
        }
        if (j != std::min<int64_t>(mDims[1] - 1, (y + 1) * mCell + 1)) continue;
        // The span's last row: reduce over each cell's x span.
        for (int64_t c = 0; c < cx; ++c) {
            const size_t a = size_t(std::max<int64_t>(0, c * mCell - 1));
            const size_t b = size_t(std::min<int64_t>(mDims[0] - 1, (c + 1) * mCell + 1));
            V sMin = lo[a], sMax = hi[a];
            float gMax = g ? float(gm[a]) : std::numeric_limits<float>::infinity();
            for (size_t i = a + 1; i <= b; ++i) {
                sMin = std::min(sMin, lo[i]);
                sMax = std::max(sMax, hi[i]);
                if (g) gMax = std::max(gMax, float(gm[i]));
            }
            const CellRange r{toS(sMin), toS(sMax), gMax};
            for (int64_t z = z0; z <= z1; ++z) merge(bands.mLayers[size_t(z - bands.mFirstLayer) * layer + size_t(c + cx * y)], r);
        }
    }
}

void CellRangeRows::addRow(int64_t j, int64_t k, const float* s, const float* g, Bands& bands)
{
    reduceRow(j, k, s, g, bands, [](float x) { return x; });
}

template <class T>
void CellRangeRows::addValueRow(int64_t j, int64_t k, const T* v, double lo, double hi, BandsOf<T>& bands)
{
    static_assert(std::is_integral_v<T>);
    reduceRow(j, k, v, nullptr, bands, [lo, hi](T x) {
        double s;
        normaliseRun(&x, 1, lo, hi, &s);
        return float(s);
    });
}

template <class V>
void CellRangeRows::flush(BandsOf<V>& bands)
{
    const size_t layer = size_t(mCells[0] * mCells[1]);
    const std::lock_guard<std::mutex> lock(mMerge);
    CellRange* out = mOut.data() + size_t(bands.mFirstLayer) * layer;
    for (size_t i = 0; i < bands.mLayers.size(); ++i) merge(out[i], bands.mLayers[i]);
    bands.mLayers.clear();
}

template void CellRangeRows::flush(BandsOf<float>&);  // for the packing pass

std::vector<CellRange> CellRangeRows::finish()
{
    // The rows gave |∇s/G|²: the root of the largest is the largest root (the root is
    // monotonic and correctly rounded), one root per cell instead of per voxel.
    tbb::parallel_for(tbb::blocked_range<size_t>(0, mOut.size()), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i < r.end(); ++i) mOut[i].gMax = std::sqrt(mOut[i].gMax);
    });
    return std::move(mOut);
}

}  // namespace voxel_rows

std::vector<CellRange> cellRanges(const RawGrid& grid, double lo, double hi, std::optional<double> gradientMax,
                                  int cell)
{
    const auto d = grid.dims;
    const size_t nx = size_t(d[0]);
    CellRangeRows rows(d, cell);
    const double inv = gradientMax && *gradientMax > 0 ? 1.0 / *gradientMax : 0.0;
    RowScratchPerThread scratch;
    dispatchType(grid.type, [&](auto tag) {
        using T = decltype(tag);
        const T* v = typedData<T>(grid);
        tbb::parallel_for(tbb::blocked_range<int64_t>(0, d[2], slabGrain(grid)), [&](const tbb::blocked_range<int64_t>& r) {
            std::vector<float> s(nx), g(gradientMax ? nx : 0);
            CellRangeRows::Bands bands;
            if constexpr (std::is_integral_v<T>)
                if (!gradientMax) {
                    CellRangeRows::BandsOf<T> native;
                    for (int64_t k = r.begin(); k < r.end(); ++k)
                        for (int64_t j = 0; j < d[1]; ++j) rows.addValueRow(j, k, v + size_t(j + d[1] * k) * nx, lo, hi, native);
                    rows.flush(native);
                    return;
                }
            if (!gradientMax) {
                std::vector<double> row(nx);
                for (int64_t k = r.begin(); k < r.end(); ++k)
                    for (int64_t j = 0; j < d[1]; ++j) {
                        normaliseRun(v + size_t(j + d[1] * k) * nx, nx, lo, hi, row.data());
                        for (size_t i = 0; i < nx; ++i) s[i] = float(row[i]);
                        rows.addRow(j, k, s.data(), nullptr, bands);
                    }
                rows.flush(bands);
                return;
            }
            // The packed layout's components, and the squared magnitude the skipping bounds use.
            auto component = [inv](double c) { return float(double(float(c)) * inv); };
            gradientRowParts<T>(
                grid, lo, hi, r.begin(), r.end(), scratch.local(),
                [&](int64_t j, int64_t k, const double* sd, const double* x, const RowDifferences& yz) {
                    auto row = [&](auto y, auto z) {  // y(i), z(i): the row's differences
#pragma omp simd
                        for (size_t i = 0; i < nx; ++i) {
                            const float fx = component(x[i]), fy = component(y(i)), fz = component(z(i));
                            s[i] = float(sd[i]);
                            g[i] = fx * fx + fy * fy + fz * fz;
                        }
                    };
                    const Divisor &dy = *yz.y, &dz = *yz.z;
                    if (dy.exact && dz.exact)  // the usual case, a loop without divisions
                        row([&](size_t i) { return (yz.yPlus[i] - yz.yMinus[i]) * dy.inv; },
                            [&](size_t i) { return (yz.zPlus[i] - yz.zMinus[i]) * dz.inv; });
                    else
                        row([&](size_t i) { return difference(yz.yPlus[i], yz.yMinus[i], dy); },
                            [&](size_t i) { return difference(yz.zPlus[i], yz.zMinus[i], dz); });
                    rows.addRow(j, k, s.data(), g.data(), bands);
                });
            rows.flush(bands);
        });
    });
    return rows.finish();
}

}  // namespace ibatm
