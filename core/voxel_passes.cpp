/// @file voxel_passes.cpp
/// @brief The streaming passes over a dense volume's native voxels.
///
/// Gradients are computed slab by slab: each task normalises its slabs (and one on each
/// side) once into a ring of three double slabs, then takes the central differences of
/// whole rows in loops the compiler vectorises. The arithmetic is the one of SPEC §2 in
/// double, in the same order and with the same divisions (a division by a power of two
/// is done as the multiplication it equals), so the results are bit for bit those of the
/// plain per-voxel formula (tests/unit/voxel_passes_test.cpp holds them to it).
#include "core/voxel_passes.h"

#include "core/volume.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#if defined(__AVX__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace ibatm {

namespace {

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
constexpr size_t kChunk = size_t(1) << 18;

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

/// Runs the gradient of every row of slabs [k0, k1) through rowDone(j, k, s, gx, gy, gz),
/// each a row of dims[0] doubles.
template <class T, class RowDone>
void gradientRows(const RawGrid& g, double lo, double hi, int64_t k0, int64_t k1, RowDone&& rowDone)
{
    const auto d = g.dims;
    const size_t nx = size_t(d[0]), slab = size_t(d[0] * d[1]);
    const Divisor one[3] = {Divisor(g.spacing[0]), Divisor(g.spacing[1]), Divisor(g.spacing[2])};
    const Divisor two[3] = {Divisor(2.0 * g.spacing[0]), Divisor(2.0 * g.spacing[1]), Divisor(2.0 * g.spacing[2])};
    const T* v = typedData<T>(g);

    // A ring of normalised slabs: slab k lives at ring[k % 3] (k − 1, k, k + 1 never collide).
    std::vector<double> ring(3 * slab);
    int64_t held[3] = {-1, -1, -1};
    auto slabAt = [&](int64_t k) { return ring.data() + size_t(k % 3) * slab; };
    auto ensure = [&](int64_t k) {
        if (held[k % 3] == k) return;
        normaliseRun(v + size_t(k) * slab, slab, lo, hi, slabAt(k));
        held[k % 3] = k;
    };
    std::vector<double> gx(nx), gy(nx), gz(nx), zero(nx, 0.0);
    for (int64_t k = k0; k < k1; ++k) {
        const Neighbours zn = d[2] > 1 ? neighbours(k, d[2]) : Neighbours{};
        for (int64_t kk = std::max<int64_t>(0, k - 1); kk <= std::min(d[2] - 1, k + 1); ++kk) ensure(kk);
        const double* sk = slabAt(k);
        for (int64_t j = 0; j < d[1]; ++j) {
            const double* c = sk + size_t(j) * nx;
            gradientX(c, nx, one[0], two[0], gx.data());
            if (d[1] > 1) {
                const Neighbours yn = neighbours(j, d[1]);
                differenceRows(sk + size_t(yn.plus) * nx, sk + size_t(yn.minus) * nx, nx, yn.central ? two[1] : one[1],
                               gy.data());
            } else {
                std::copy(zero.begin(), zero.end(), gy.begin());
            }
            if (d[2] > 1) {
                differenceRows(slabAt(zn.plus) + size_t(j) * nx, slabAt(zn.minus) + size_t(j) * nx, nx,
                               zn.central ? two[2] : one[2], gz.data());
            } else {
                std::copy(zero.begin(), zero.end(), gz.begin());
            }
            rowDone(j, k, c, gx.data(), gy.data(), gz.data());
        }
    }
}

/// Slabs per task of the gradient passes: each task normalises two slabs beyond its own.
int64_t slabGrain(const RawGrid& g)
{
    const int64_t slab = std::max<int64_t>(1, g.dims[0] * g.dims[1]);
    return std::max<int64_t>(4, std::min<int64_t>(g.dims[2] / 8 + 1, (int64_t(1) << 24) / slab));
}

}  // namespace

ValueRange scanValueRange(const RawGrid& grid)
{
    struct Partial {
        double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
        size_t nonFinite = 0;
    };
    const size_t n = grid.voxelCount();
    Partial total;
    dispatchType(grid.type, [&](auto tag) {
        using T = decltype(tag);
        const T* v = typedData<T>(grid);
        total = tbb::parallel_reduce(
            tbb::blocked_range<size_t>(0, n, kChunk), Partial{},
            [&](const tbb::blocked_range<size_t>& r, Partial p) {
                if constexpr (std::is_integral_v<T>) {
                    T lo = std::numeric_limits<T>::max(), hi = std::numeric_limits<T>::lowest();
#pragma omp simd reduction(min : lo) reduction(max : hi)
                    for (size_t i = r.begin(); i < r.end(); ++i) {
                        lo = std::min(lo, v[i]);
                        hi = std::max(hi, v[i]);
                    }
                    p.lo = std::min(p.lo, double(lo));
                    p.hi = std::max(p.hi, double(hi));
                } else {
                    // Non-finite voxels are left out: x − x is 0 only for finite x.
                    T lo = std::numeric_limits<T>::infinity(), hi = -std::numeric_limits<T>::infinity();
                    size_t bad = 0;
#pragma omp simd reduction(min : lo) reduction(max : hi) reduction(+ : bad)
                    for (size_t i = r.begin(); i < r.end(); ++i) {
                        const T x = v[i];
                        const bool finite = x - x == T(0);
                        lo = finite && x < lo ? x : lo;
                        hi = finite && x > hi ? x : hi;
                        bad += finite ? 0 : 1;
                    }
                    p.lo = std::min(p.lo, double(lo));
                    p.hi = std::max(p.hi, double(hi));
                    p.nonFinite += bad;
                }
                return p;
            },
            [](Partial a, const Partial& b) {
                a.lo = std::min(a.lo, b.lo);
                a.hi = std::max(a.hi, b.hi);
                a.nonFinite += b.nonFinite;
                return a;
            });
    });
    ValueRange r;
    r.nonFinite = total.nonFinite;
    if (total.nonFinite < n) {  // else nothing is finite: an empty range
        r.min = total.lo;
        r.max = total.hi;
    }
    return r;
}

void normaliseValues(const RawGrid& grid, double lo, double hi, float* out)
{
    dispatchType(grid.type, [&](auto tag) {
        using T = decltype(tag);
        const T* v = typedData<T>(grid);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, grid.voxelCount(), kChunk), [&](const tbb::blocked_range<size_t>& r) {
            constexpr size_t kRun = 1024;
            double s[kRun];
            for (size_t i = r.begin(); i < r.end(); i += kRun) {
                const size_t n = std::min(kRun, r.end() - i);
                normaliseRun(v + i, n, lo, hi, s);
                for (size_t t = 0; t < n; ++t) out[i + t] = float(s[t]);
            }
        });
    });
}

double gradientMax(const RawGrid& grid, double lo, double hi)
{
    // max √x = √(max x): the square root is monotonic and correctly rounded, so one root
    // of the largest squared magnitude is the largest root.
    double max2 = 0;
    dispatchType(grid.type, [&](auto tag) {
        using T = decltype(tag);
        max2 = tbb::parallel_reduce(
            tbb::blocked_range<int64_t>(0, grid.dims[2], slabGrain(grid)), 0.0,
            [&](const tbb::blocked_range<int64_t>& r, double m) {
                const size_t nx = size_t(grid.dims[0]);
                gradientRows<T>(grid, lo, hi, r.begin(), r.end(),
                                [&](int64_t, int64_t, const double*, const double* x, const double* y, const double* z) {
                                    double rowMax = 0;
#pragma omp simd reduction(max : rowMax)
                                    for (size_t i = 0; i < nx; ++i)
                                        rowMax = std::max(rowMax, x[i] * x[i] + y[i] * y[i] + z[i] * z[i]);
                                    m = std::max(m, rowMax);
                                });
                return m;
            },
            [](double a, double b) { return std::max(a, b); });
    });
    return std::sqrt(max2);
}

namespace {

/// Writes n records {s, ∇s/G} from rows of doubles; `stream` stores past the caches
/// (the layout is larger than they are, and the render reads it from memory anyway).
void packRow(const double* s, const double* x, const double* y, const double* z, size_t n, double inv, bool stream,
             float* rec)
{
    size_t i = 0;
#if defined(__AVX__)
    // Four records at a time: the four channels of four voxels, transposed.
    const __m256d scale = _mm256_set1_pd(inv);
    auto scaled = [&](const double* c) {
        // ∇s is rounded to float before it is scaled (the layout's bits).
        return _mm256_cvtpd_ps(_mm256_mul_pd(_mm256_cvtps_pd(_mm256_cvtpd_ps(_mm256_loadu_pd(c))), scale));
    };
    for (; i + 4 <= n; i += 4) {
        __m128 r0 = _mm256_cvtpd_ps(_mm256_loadu_pd(s + i)), r1 = scaled(x + i), r2 = scaled(y + i), r3 = scaled(z + i);
        _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
        float* o = rec + 4 * i;
        if (stream) {
            _mm_stream_ps(o, r0);
            _mm_stream_ps(o + 4, r1);
            _mm_stream_ps(o + 8, r2);
            _mm_stream_ps(o + 12, r3);
        } else {
            _mm_storeu_ps(o, r0);
            _mm_storeu_ps(o + 4, r1);
            _mm_storeu_ps(o + 8, r2);
            _mm_storeu_ps(o + 12, r3);
        }
    }
#else
    (void)stream;
#endif
    for (; i < n; ++i) {
        rec[4 * i + 0] = float(s[i]);
        rec[4 * i + 1] = float(double(float(x[i])) * inv);
        rec[4 * i + 2] = float(double(float(y[i])) * inv);
        rec[4 * i + 3] = float(double(float(z[i])) * inv);
    }
}

/// Layouts past this size are written with streaming stores.
constexpr size_t kStreamBytes = size_t(64) << 20;

}  // namespace

void packValueGradients(const RawGrid& grid, double lo, double hi, double gMax,
                        const std::array<int64_t, 3>& strides, float* out)
{
    const double inv = gMax > 0 ? 1.0 / gMax : 0.0;
    // Streaming stores need 16-byte records aligned to 16 bytes.
    const bool stream = grid.voxelCount() * 16 >= kStreamBytes && reinterpret_cast<uintptr_t>(out) % 16 == 0;
    dispatchType(grid.type, [&](auto tag) {
        using T = decltype(tag);
        tbb::parallel_for(tbb::blocked_range<int64_t>(0, grid.dims[2], slabGrain(grid)), [&](const tbb::blocked_range<int64_t>& r) {
            const size_t nx = size_t(grid.dims[0]);
            gradientRows<T>(grid, lo, hi, r.begin(), r.end(),
                            [&](int64_t j, int64_t k, const double* s, const double* x, const double* y, const double* z) {
                                packRow(s, x, y, z, nx, inv, stream, out + 4 * (j * strides[1] + k * strides[2]));
                            });
#if defined(__AVX__)
            if (stream) _mm_sfence();  // the streamed records are visible before the task ends
#endif
        });
    });
}

namespace {

int64_t cellCount(int64_t n, int cell) { return std::max<int64_t>(1, (n - 1 + cell - 1) / cell); }

/// The cells along an axis whose span holds index i, [first, last]: cell c spans
/// [c·cell − 1, c·cell + cell + 1], so (i − cell − 1)/cell ≤ c ≤ (i + 1)/cell.
std::pair<int64_t, int64_t> cellsHolding(int64_t i, int cell, int64_t cells)
{
    const int64_t first = i - cell - 1 <= 0 ? 0 : (i - 2) / cell;
    return {first, std::min<int64_t>(cells - 1, (i + 1) / cell)};
}

void merge(CellRange& a, const CellRange& b)
{
    a.sMin = std::min(a.sMin, b.sMin);
    a.sMax = std::max(a.sMax, b.sMax);
    a.gMax = std::max(a.gMax, b.gMax);
}

CellRange emptyCell()
{
    constexpr float kInf = std::numeric_limits<float>::infinity();
    return {kInf, -kInf, 0.0f};
}

}  // namespace

std::vector<CellRange> cellRanges(const RawGrid& grid, double lo, double hi, std::optional<double> gradientMax,
                                  int cell)
{
    const auto d = grid.dims;
    const int64_t cx = cellCount(d[0], cell), cy = cellCount(d[1], cell), cz = cellCount(d[2], cell);
    const size_t nx = size_t(d[0]);
    // Pass 1, slab by slab: each slab's ranges per cell column (cx, cy).
    std::vector<CellRange> perSlab(size_t(cx * cy * d[2]), emptyCell());
    const double inv = gradientMax && *gradientMax > 0 ? 1.0 / *gradientMax : 0.0;
    auto reduceRow = [&](int64_t j, int64_t k, const float* s, const float* g) {
        const auto [y0, y1] = cellsHolding(j, cell, cy);
        CellRange* slab = perSlab.data() + size_t(k * cx * cy);
        for (int64_t c = 0; c < cx; ++c) {
            CellRange r = emptyCell();
            const size_t a = size_t(std::max<int64_t>(0, c * cell - 1));
            const size_t b = size_t(std::min<int64_t>(d[0] - 1, (c + 1) * cell + 1));
            for (size_t i = a; i <= b; ++i) {
                r.sMin = std::min(r.sMin, s[i]);
                r.sMax = std::max(r.sMax, s[i]);
                r.gMax = std::max(r.gMax, g[i]);
            }
            for (int64_t y = y0; y <= y1; ++y) merge(slab[size_t(c + cx * y)], r);
        }
    };
    dispatchType(grid.type, [&](auto tag) {
        using T = decltype(tag);
        const T* v = typedData<T>(grid);
        tbb::parallel_for(tbb::blocked_range<int64_t>(0, d[2], slabGrain(grid)), [&](const tbb::blocked_range<int64_t>& r) {
            std::vector<float> s(nx), g(nx, std::numeric_limits<float>::infinity());
            if (!gradientMax) {
                std::vector<double> row(nx);
                for (int64_t k = r.begin(); k < r.end(); ++k)
                    for (int64_t j = 0; j < d[1]; ++j) {
                        normaliseRun(v + size_t(j + d[1] * k) * nx, nx, lo, hi, row.data());
                        for (size_t i = 0; i < nx; ++i) s[i] = float(row[i]);
                        reduceRow(j, k, s.data(), g.data());
                    }
                return;
            }
            gradientRows<T>(grid, lo, hi, r.begin(), r.end(),
                            [&](int64_t j, int64_t k, const double* sd, const double* x, const double* y, const double* z) {
#pragma omp simd
                                for (size_t i = 0; i < nx; ++i) {
                                    // The packed layout's components, and the magnitude the skipping bounds use.
                                    const float fx = float(double(float(x[i])) * inv);
                                    const float fy = float(double(float(y[i])) * inv);
                                    const float fz = float(double(float(z[i])) * inv);
                                    s[i] = float(sd[i]);
                                    g[i] = std::sqrt(fx * fx + fy * fy + fz * fz);
                                }
                                reduceRow(j, k, s.data(), g.data());
                            });
        });
    });
    // Pass 2: each cell gathers the slabs of its span.
    std::vector<CellRange> out(size_t(cx * cy * cz), emptyCell());
    tbb::parallel_for(int64_t(0), cz, [&](int64_t c) {
        const int64_t k0 = std::max<int64_t>(0, c * cell - 1), k1 = std::min<int64_t>(d[2] - 1, (c + 1) * cell + 1);
        CellRange* cells = out.data() + size_t(c * cx * cy);
        for (int64_t k = k0; k <= k1; ++k) {
            const CellRange* slab = perSlab.data() + size_t(k * cx * cy);
            for (size_t i = 0; i < size_t(cx * cy); ++i) merge(cells[i], slab[i]);
        }
    });
    return out;
}

}  // namespace ibatm
