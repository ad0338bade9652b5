/// @file voxel_rows.h
/// @brief The row machinery of the voxel passes (core/voxel_passes.cpp, cell_ranges.cpp):
/// normalisation and numpy.gradient of whole rows of voxels, in loops the compiler
/// vectorises, with SPEC §2's arithmetic in double in its order (so the results are bit
/// for bit those of the per-voxel formula). Internal to core.
#pragma once

#include "core/huge_page_allocator.h"
#include "core/raw_grid.h"
#include "core/voxel_passes.h"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <mutex>
#include <type_traits>
#include <vector>

namespace ibatm::voxel_rows {

/// Calls f(T{}) with the grid's voxel type.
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
const T* typedData(const RawGrid& g)
{
    return reinterpret_cast<const T*>(g.data.data());
}

/// Voxels per task of the element-wise passes: large enough to amortise a task, small
/// enough to balance two threads on small volumes.
inline constexpr size_t kChunk = size_t(1) << 18;

/// normaliseValue() of n voxels, in a form the compiler vectorises: the comparisons
/// leave NaN as it is, NaN is then replaced by 0, and ±Inf are set last (they give 1
/// and 0 even where the window is empty or hi − lo overflows).
template <class T>
void normaliseRun(const T* v, size_t n, double lo, double hi, double* out)
{
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const bool empty = !(hi > lo);
    const double range = hi - lo;
#pragma omp simd
    for (size_t i = 0; i < n; ++i) {
        const double x = double(v[i]);
        double s = empty ? 0.0 : (x - lo) / range;
        s = s < 0.0 ? 0.0 : s;
        s = s > 1.0 ? 1.0 : s;
        s = s == s ? s : 0.0;
        if constexpr (!std::is_integral_v<T>) {
            s = x == kInf ? 1.0 : s;
            s = x == -kInf ? 0.0 : s;
        }
        out[i] = s;
    }
}

/// x / d, where d is a power of two: the multiplication by its reciprocal is exact.
struct Divisor {
    double d = 1, inv = 1;
    bool exact = true;
    explicit Divisor(double divisor) : d(divisor), inv(1.0 / divisor)
    {
        int e = 0;
        exact = std::frexp(divisor, &e) == 0.5;
    }
};

/// One axis of numpy.gradient(edge_order=1) between two rows: out = (a − b) / d.
template <bool Exact>
inline void differenceRows(const double* a, const double* b, size_t n, const Divisor& d, double* out)
{
#pragma omp simd
    for (size_t i = 0; i < n; ++i) out[i] = Exact ? (a[i] - b[i]) * d.inv : (a[i] - b[i]) / d.d;
}

inline void differenceRows(const double* a, const double* b, size_t n, const Divisor& d, double* out)
{
    if (d.exact)
        differenceRows<true>(a, b, n, d, out);
    else
        differenceRows<false>(a, b, n, d, out);
}

/// ∇s along x of one row of n voxels (central inside, one-sided at the ends).
inline void gradientX(const double* c, size_t n, const Divisor& one, const Divisor& two, double* out)
{
    if (n == 1) {
        out[0] = 0.0;
        return;
    }
    out[0] = one.exact ? (c[1] - c[0]) * one.inv : (c[1] - c[0]) / one.d;
    if (n > 2) differenceRows(c + 2, c, n - 2, two, out + 1);
    out[n - 1] = one.exact ? (c[n - 1] - c[n - 2]) * one.inv : (c[n - 1] - c[n - 2]) / one.d;
}

/// The rows a component along y or z differences at index c of an axis of len voxels:
/// a − b over d (SPEC §2's one-sided faces, central inside); len == 1 gives no rows.
struct Neighbours {
    int64_t plus = 0, minus = 0;
    bool central = false;
};
inline Neighbours neighbours(int64_t c, int64_t len)
{
    if (c == 0) return {1, 0, false};
    if (c == len - 1) return {len - 1, len - 2, false};
    return {c + 1, c - 1, true};
}

/// What gradientRows() works in: a ring of three normalised slabs and four rows. A pass
/// keeps one per thread (RowScratchPerThread) for all its tasks: a 1024² ring is 24 MiB,
/// and a fresh one per task faulted in more pages than the pass wrote.
struct RowScratch {
    std::vector<double, HugePageAllocator<double>> ring;  // uninitialised: filled before read
    std::vector<double> gx, gy, gz, zero;
};
using RowScratchPerThread = tbb::enumerable_thread_specific<RowScratch>;

/// The differences along y and z that make one row's ∇s, for a caller that fuses them
/// with what it does next: component y is (yPlus − yMinus) over `y`, z likewise; along a
/// one-voxel axis both rows are the zero row (0 − 0 = +0, as a copy of zeros gives).
struct RowDifferences {
    const double *yPlus, *yMinus, *zPlus, *zMinus;
    const Divisor *y, *z;
};

/// differenceRows()'s arithmetic on one element.
inline double difference(double a, double b, const Divisor& d) { return d.exact ? (a - b) * d.inv : (a - b) / d.d; }

/// SPEC §2's divisors along each axis: h one-sided, 2h central (and 1 for the zero rows).
struct AxisDivisors {
    explicit AxisDivisors(const std::array<double, 3>& h)
        : one{Divisor(h[0]), Divisor(h[1]), Divisor(h[2])}, two{Divisor(2 * h[0]), Divisor(2 * h[1]), Divisor(2 * h[2])}
    {
    }
    Divisor one[3], two[3], unit{1.0};
};

/// Row (j, k)'s differences along y and z: rowAt(jj, kk) gives the normalised row
/// (jj, kk) (called once for each row used, never for the row itself), `zero` a row of zeros.
template <class RowAt>
RowDifferences rowDifferences(const std::array<int64_t, 3>& d, int64_t j, int64_t k, const AxisDivisors& div,
                              const double* zero, RowAt&& rowAt)
{
    RowDifferences r{zero, zero, zero, zero, &div.unit, &div.unit};
    if (d[1] > 1) {
        const Neighbours n = neighbours(j, d[1]);
        r.yPlus = rowAt(n.plus, k), r.yMinus = rowAt(n.minus, k), r.y = n.central ? &div.two[1] : &div.one[1];
    }
    if (d[2] > 1) {
        const Neighbours n = neighbours(k, d[2]);
        r.zPlus = rowAt(j, n.plus), r.zMinus = rowAt(j, n.minus), r.z = n.central ? &div.two[2] : &div.one[2];
    }
    return r;
}

/// The y and z components of a row's ∇s into scratch.gy and gz (sized nx).
inline void differencesYZ(const RowDifferences& r, size_t nx, RowScratch& scratch)
{
    differenceRows(r.yPlus, r.yMinus, nx, *r.y, scratch.gy.data());
    differenceRows(r.zPlus, r.zMinus, nx, *r.z, scratch.gz.data());
}

/// Walks every row of slabs [k0, k1) as rowDone(j, k, s, gx, diffs): the row's normalised
/// values and ∇s along x (dims[0] doubles each) and what its y and z components are made
/// of; the rows of a slab in order of j.
template <class T, class RowDone>
void gradientRowParts(const RawGrid& g, double lo, double hi, int64_t k0, int64_t k1, RowScratch& scratch,
                      RowDone&& rowDone)
{
    const auto d = g.dims;
    const size_t nx = size_t(d[0]), slab = size_t(d[0] * d[1]);
    const AxisDivisors div(g.spacing);
    const T* v = typedData<T>(g);

    // A ring of normalised slabs: slab k lives at ring[k % 3] (k − 1, k, k + 1 never collide).
    auto& ring = scratch.ring;
    if (ring.size() < 3 * slab) ring.resize(3 * slab);
    int64_t held[3] = {-1, -1, -1};
    auto slabAt = [&](int64_t k) { return ring.data() + size_t(k % 3) * slab; };
    auto ensure = [&](int64_t k) {
        if (held[k % 3] == k) return;
        normaliseRun(v + size_t(k) * slab, slab, lo, hi, slabAt(k));
        held[k % 3] = k;
    };
    auto& gx = scratch.gx;
    gx.resize(nx), scratch.zero.assign(nx, 0.0);
    auto rowAt = [&](int64_t jj, int64_t kk) -> const double* { return slabAt(kk) + size_t(jj) * nx; };
    for (int64_t k = k0; k < k1; ++k) {
        for (int64_t kk = std::max<int64_t>(0, k - 1); kk <= std::min(d[2] - 1, k + 1); ++kk) ensure(kk);
        for (int64_t j = 0; j < d[1]; ++j) {
            const double* c = rowAt(j, k);
            gradientX(c, nx, div.one[0], div.two[0], gx.data());
            rowDone(j, k, c, gx.data(), rowDifferences(d, j, k, div, scratch.zero.data(), rowAt));
        }
    }
}

/// Runs the gradient of every row of slabs [k0, k1) through rowDone(j, k, s, gx, gy, gz),
/// each a row of dims[0] doubles; the rows of a slab in order of j.
template <class T, class RowDone>
void gradientRows(const RawGrid& g, double lo, double hi, int64_t k0, int64_t k1, RowScratch& scratch, RowDone&& rowDone)
{
    const size_t nx = size_t(g.dims[0]);
    scratch.gy.resize(nx), scratch.gz.resize(nx);
    gradientRowParts<T>(g, lo, hi, k0, k1, scratch,
                        [&](int64_t j, int64_t k, const double* s, const double* gx, const RowDifferences& r) {
                            differencesYZ(r, nx, scratch);
                            rowDone(j, k, s, gx, scratch.gy.data(), scratch.gz.data());
                        });
}

/// The largest |∇s|² of a row of components (gradientMax's reduction).
inline double rowMax2(const double* x, const double* y, const double* z, size_t n)
{
    double m = 0;
#pragma omp simd reduction(max : m)
    for (size_t i = 0; i < n; ++i) m = std::max(m, x[i] * x[i] + y[i] * y[i] + z[i] * z[i]);
    return m;
}

/// The gradient of the one row (j, k) into scratch.gx, gy, gz, with gradientRows()'s
/// arithmetic (the same calls on the same normalised rows: the same bits), normalising
/// only the up to five rows it differences.
template <class T>
void gradientOfRow(const RawGrid& g, double lo, double hi, int64_t j, int64_t k, RowScratch& scratch)
{
    const auto d = g.dims;
    const size_t nx = size_t(d[0]);
    const AxisDivisors div(g.spacing);
    const T* v = typedData<T>(g);
    auto& ring = scratch.ring;
    if (ring.size() < 5 * nx) ring.resize(5 * nx);
    int slot = 0;
    auto rowAt = [&](int64_t jj, int64_t kk) -> const double* {
        double* out = ring.data() + size_t(slot++) * nx;
        normaliseRun(v + (size_t(kk) * size_t(d[1]) + size_t(jj)) * nx, nx, lo, hi, out);
        return out;
    };
    scratch.gx.resize(nx), scratch.gy.resize(nx), scratch.gz.resize(nx), scratch.zero.assign(nx, 0.0);
    const double* c = rowAt(j, k);
    gradientX(c, nx, div.one[0], div.two[0], scratch.gx.data());
    differencesYZ(rowDifferences(d, j, k, div, scratch.zero.data(), rowAt), nx, scratch);
}

/// Slabs per task of the gradient passes: each task normalises two slabs beyond its own.
inline int64_t slabGrain(const RawGrid& g)
{
    const int64_t slab = std::max<int64_t>(1, g.dims[0] * g.dims[1]);
    return std::max<int64_t>(4, std::min<int64_t>(g.dims[2] / 8 + 1, (int64_t(1) << 24) / slab));
}

/// MacroGrid's fine cells (cellRanges()) built from rows of float s and |∇s/G|² as a pass
/// produces them (finish() takes the roots): addRow() is safe from several threads for
/// different slabs k, each slab's rows from one thread in order of j (as gradientRows()
/// gives them), each task with its own bands, flushed once its last row is in.
class CellRangeRows {
public:
    CellRangeRows(const std::array<int64_t, 3>& dims, int cell);
    /// What a task keeps: the rows of the cells in progress along y, reduced
    /// element-wise, of values of type V; and the cells of the layers (along z) its
    /// slabs reach, until flush().
    template <class V>
    class BandsOf {
        friend class CellRangeRows;
        std::vector<V> mRows;
        std::vector<CellRange> mLayers;  // layers mFirstLayer, mFirstLayer + 1, … of cx × cy cells
        int64_t mFirstLayer = 0;
    };
    using Bands = BandsOf<float>;
    /// A row of float s and, unless null (no gradients: gMax +inf), |∇s/G|².
    void addRow(int64_t j, int64_t k, const float* s, const float* g, Bands& bands);
    /// A row of integer voxels v of a volume without gradients: the minimum and maximum
    /// are taken on the voxels, and only each cell's pair is normalised. Normalisation is
    /// monotonic and meets no NaN here, so these are the bits of normalising every voxel
    /// first and passing the rows to addRow() without g.
    template <class T>
    void addValueRow(int64_t j, int64_t k, const T* v, double lo, double hi, BandsOf<T>& bands);
    /// Merges a task's cells into the grid's (from any thread), once its last row is in.
    template <class V>
    void flush(BandsOf<V>& bands);
    /// The cells, once every task has flushed.
    std::vector<CellRange> finish();

private:
    /// addRow() on values of type V (g null: no gradients, gMax +inf), toS(V) the float s
    /// of a cell's extreme value.
    template <class V, class ToS>
    void reduceRow(int64_t j, int64_t k, const V* s, const float* g, BandsOf<V>& bands, ToS toS);

    std::array<int64_t, 3> mDims, mCells{};
    int mCell;
    /// Every cell, |∇s/G|² in gMax until finish(). A layer's slabs may come from two
    /// tasks, so tasks merge into it (under mMerge) rather than owning it: 25 MB at
    /// 1024³, where a partial per slab took 200 MB of fresh pages.
    std::vector<CellRange> mOut;
    std::mutex mMerge;
};

}  // namespace ibatm::voxel_rows
