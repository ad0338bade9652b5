/// @file voxel_passes.cpp
/// @brief The streaming passes over a dense volume's native voxels.
///
/// Gradients are computed slab by slab: each task normalises its slabs (and one on each
/// side) once into a ring of three double slabs, then takes the central differences of
/// whole rows in loops the compiler vectorises (the packing pass takes those along y and
/// z in its own loop, as it writes the records). The arithmetic is the one of SPEC §2 in
/// double, in the same order and with the same divisions (a division by a power of two
/// is done as the multiplication it equals), so the results are bit for bit those of the
/// plain per-voxel formula (tests/unit/voxel_passes_test.cpp holds them to it).
#include "core/voxel_passes.h"

#include "core/consumed_slabs.h"
#include "core/volume.h"
#include "core/voxel_rows.h"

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
#include <optional>
#include <vector>

namespace ibatm {

using namespace voxel_rows;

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
                    // No `omp simd` here: GCC 12 leaves its min/max reduction of 8- and 16-bit
                    // integers scalar (2 GiB of uint16 took 1.9 s), and vectorises this loop.
                    T lo = std::numeric_limits<T>::max(), hi = std::numeric_limits<T>::lowest();
                    for (size_t i = r.begin(); i < r.end(); ++i) {
                        const T x = v[i];
                        lo = x < lo ? x : lo;
                        hi = x > hi ? x : hi;
                    }
                    p.lo = std::min(p.lo, double(lo));
                    p.hi = std::max(p.hi, double(hi));
                } else {
                    // Non-finite voxels are left out: x − x is 0 only for finite x. Runs of at
                    // most 2^20 voxels from their start, with a 32-bit count: with a 64-bit one,
                    // GCC 12 took 64-bit lanes and gathered the voxels (2.3 GB/s on one thread).
                    constexpr T kInf = std::numeric_limits<T>::infinity();
                    constexpr size_t kRun = size_t(1) << 20;
                    T lo = kInf, hi = -kInf;
                    for (size_t b = r.begin(); b < r.end(); b += kRun) {
                        const T* run = v + b;
                        const size_t m = std::min(kRun, r.end() - b);
                        uint32_t bad = 0;
#pragma omp simd reduction(min : lo) reduction(max : hi) reduction(+ : bad)
                        for (size_t i = 0; i < m; ++i) {
                            const T x = run[i];
                            const bool finite = x - x == T(0);
                            lo = std::min(lo, finite ? x : kInf);
                            hi = std::max(hi, finite ? x : -kInf);
                            bad += finite ? 0u : 1u;
                        }
                        p.nonFinite += bad;
                    }
                    p.lo = std::min(p.lo, double(lo));
                    p.hi = std::max(p.hi, double(hi));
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

double gradientMaxOfEveryVoxel(const RawGrid& grid, double lo, double hi)
{
    // max √x = √(max x): the square root is monotonic and correctly rounded, so one root
    // of the largest squared magnitude is the largest root.
    double max2 = 0;
    RowScratchPerThread scratch;
    dispatchType(grid.type, [&](auto tag) {
        using T = decltype(tag);
        max2 = tbb::parallel_reduce(
            tbb::blocked_range<int64_t>(0, grid.dims[2], slabGrain(grid)), 0.0,
            [&](const tbb::blocked_range<int64_t>& r, double m) {
                const size_t nx = size_t(grid.dims[0]);
                gradientRows<T>(grid, lo, hi, r.begin(), r.end(), scratch.local(),
                                [&](int64_t, int64_t, const double*, const double* x, const double* y, const double* z) {
                                    m = std::max(m, rowMax2(x, y, z, nx));
                                });
                return m;
            },
            [](double a, double b) { return std::max(a, b); });
    });
    return std::sqrt(max2);
}

namespace {

/// Writes n records {s, ∇s/G} from a row of s, its ∇s along x and the rows its y and z
/// components are the differences of (taken here, in registers: the same arithmetic as
/// differenceRows()); `stream` stores past the caches (the layout is larger than they
/// are, and the render reads it from memory anyway). With `sOut` and `gOut`, also the
/// float s and |∇s/G|² of each record (for the cells).
void packRow(const double* s, const double* x, const RowDifferences& d, size_t n, double inv, bool stream, float* rec,
             float* sOut, float* gOut)
{
    size_t i = 0;
#if defined(__AVX__)
    // ∇s is rounded to float before it is scaled (the layout's bits).
    const Divisor &dy = *d.y, &dz = *d.z;
#endif
#if defined(__AVX512F__)
    // Eight records (two cache lines) at a time where they start on a line: the four
    // channels of eight voxels, transposed in 128-bit lanes, stored as whole lines.
    if (reinterpret_cast<uintptr_t>(rec) % 64 == 0) {
        const __m512d scale8 = _mm512_set1_pd(inv);
        auto scaled8 = [&](__m512d c) { return _mm512_cvtpd_ps(_mm512_mul_pd(_mm512_cvtps_pd(_mm512_cvtpd_ps(c)), scale8)); };
        auto difference8 = [](const double* a, const double* b, const Divisor& div) {
            const __m512d t = _mm512_sub_pd(_mm512_loadu_pd(a), _mm512_loadu_pd(b));
            return div.exact ? _mm512_mul_pd(t, _mm512_set1_pd(div.inv)) : _mm512_div_pd(t, _mm512_set1_pd(div.d));
        };
        for (; i + 8 <= n; i += 8) {
            const __m256 r0 = _mm512_cvtpd_ps(_mm512_loadu_pd(s + i)), r1 = scaled8(_mm512_loadu_pd(x + i)),
                         r2 = scaled8(difference8(d.yPlus + i, d.yMinus + i, dy)),
                         r3 = scaled8(difference8(d.zPlus + i, d.zMinus + i, dz));
            if (sOut) {
                _mm256_storeu_ps(sOut + i, r0);
                const __m256 m =
                    _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(r1, r1), _mm256_mul_ps(r2, r2)), _mm256_mul_ps(r3, r3));
                _mm256_storeu_ps(gOut + i, m);
            }
            const __m256 t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpackhi_ps(r0, r1);
            const __m256 t2 = _mm256_unpacklo_ps(r2, r3), t3 = _mm256_unpackhi_ps(r2, r3);
            // Record v of voxels 0–3 in the low lanes of u_v, of voxels 4–7 in the high ones.
            const __m256 u0 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0));
            const __m256 u1 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
            const __m256 u2 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));
            const __m256 u3 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
            auto join = [](__m256 lo, __m256 hi) {  // AVX512F has no 32x8 insert, the 64x4 one does
                return _mm512_castpd_ps(
                    _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_castps_pd(lo)), _mm256_castps_pd(hi), 1));
            };
            const __m512 a = join(u0, u1), b = join(u2, u3);
            const __m512 line0 = _mm512_shuffle_f32x4(a, b, _MM_SHUFFLE(2, 0, 2, 0));
            const __m512 line1 = _mm512_shuffle_f32x4(a, b, _MM_SHUFFLE(3, 1, 3, 1));
            float* o = rec + 4 * i;
            if (stream) {
                _mm512_stream_ps(o, line0);
                _mm512_stream_ps(o + 16, line1);
            } else {
                _mm512_store_ps(o, line0);
                _mm512_store_ps(o + 16, line1);
            }
        }
    }
#endif
#if defined(__AVX__)
    // Four records at a time: the four channels of four voxels, transposed.
    const __m256d scale = _mm256_set1_pd(inv);
    auto scaled = [&](__m256d c) { return _mm256_cvtpd_ps(_mm256_mul_pd(_mm256_cvtps_pd(_mm256_cvtpd_ps(c)), scale)); };
    auto difference4 = [](const double* a, const double* b, const Divisor& div) {
        const __m256d t = _mm256_sub_pd(_mm256_loadu_pd(a), _mm256_loadu_pd(b));
        return div.exact ? _mm256_mul_pd(t, _mm256_set1_pd(div.inv)) : _mm256_div_pd(t, _mm256_set1_pd(div.d));
    };
    for (; i + 4 <= n; i += 4) {
        __m128 r0 = _mm256_cvtpd_ps(_mm256_loadu_pd(s + i)), r1 = scaled(_mm256_loadu_pd(x + i)),
               r2 = scaled(difference4(d.yPlus + i, d.yMinus + i, dy)),
               r3 = scaled(difference4(d.zPlus + i, d.zMinus + i, dz));
        if (sOut) {
            _mm_storeu_ps(sOut + i, r0);
            const __m128 m = _mm_add_ps(_mm_add_ps(_mm_mul_ps(r1, r1), _mm_mul_ps(r2, r2)), _mm_mul_ps(r3, r3));
            _mm_storeu_ps(gOut + i, m);
        }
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
        float* r = rec + 4 * i;
        r[0] = float(s[i]);
        r[1] = float(double(float(x[i])) * inv);
        r[2] = float(double(float(difference(d.yPlus[i], d.yMinus[i], *d.y))) * inv);
        r[3] = float(double(float(difference(d.zPlus[i], d.zMinus[i], *d.z))) * inv);
        if (sOut) {
            sOut[i] = r[0];
            gOut[i] = r[1] * r[1] + r[2] * r[2] + r[3] * r[3];
        }
    }
}

/// Layouts past this size are written with streaming stores.
constexpr size_t kStreamBytes = size_t(64) << 20;

}  // namespace

int64_t packedRecordCount(const std::array<int64_t, 3>& dims, const std::array<int64_t, 3>& strides)
{
    return strides[2] * (dims[2] - 1) + strides[1] * (dims[1] - 1) + dims[0] + 1;
}

void packValueGradients(const RawGrid& grid, double lo, double hi, double gMax,
                        const std::array<int64_t, 3>& strides, float* out, std::vector<CellRange>* cells, int cell,
                        ConsumedSlabs* consumed)
{
    const double inv = gMax > 0 ? 1.0 / gMax : 0.0;
    // Streaming stores need 16-byte records aligned to 16 bytes.
    const bool stream = grid.voxelCount() * 16 >= kStreamBytes && reinterpret_cast<uintptr_t>(out) % 16 == 0;
    std::optional<CellRangeRows> rows;
    if (cells) rows.emplace(grid.dims, cell);
    const auto& d = grid.dims;
    const int64_t records = packedRecordCount(d, strides);
    RowScratchPerThread scratch;
    dispatchType(grid.type, [&](auto tag) {
        using T = decltype(tag);
        tbb::parallel_for(tbb::blocked_range<int64_t>(0, d[2], slabGrain(grid)), [&](const tbb::blocked_range<int64_t>& r) {
            const size_t nx = size_t(d[0]);
            std::vector<float> sRow(rows ? nx : 0), gRow(rows ? nx : 0);
            CellRangeRows::Bands bands;
            gradientRowParts<T>(grid, lo, hi, r.begin(), r.end(), scratch.local(),
                                [&](int64_t j, int64_t k, const double* s, const double* x, const RowDifferences& yz) {
                                    const int64_t at = j * strides[1] + k * strides[2];
                                    packRow(s, x, yz, nx, inv, stream, out + 4 * at, rows ? sRow.data() : nullptr,
                                            gRow.data());
                                    // Zeros up to the next row: the row's padding, after a slab's last
                                    // row the slab's, after the last voxel the one record past it.
                                    const int64_t next = j + 1 < d[1]   ? at + strides[1]
                                                         : k + 1 < d[2] ? (k + 1) * strides[2]
                                                                        : records;
                                    const int64_t gap = at + int64_t(nx);
                                    if (next > gap) std::memset(out + 4 * gap, 0, size_t(next - gap) * 16);
                                    if (rows) rows->addRow(j, k, sRow.data(), gRow.data(), bands);
                                    if (consumed && j + 1 == d[1]) consumed->outputDone(k);
                                });
            if (rows) rows->flush(bands);
#if defined(__AVX__)
            if (stream) _mm_sfence();  // the streamed records are visible before the task ends
#endif
        });
    });
    if (cells) *cells = rows->finish();
}

}  // namespace ibatm
