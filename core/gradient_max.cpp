/// @file gradient_max.cpp
/// @brief G = max |∇s| (SPEC §2), screened in float and confirmed in double.
///
/// The double gradient of every voxel (gradientMaxOfEveryVoxel) costs a division per
/// voxel for normalisation alone. Here a float pass estimates, for each row of voxels,
/// the largest |∇v|² of the voxels clamped to the window (s·(hi − lo) + lo, which float
/// holds exactly when it holds lo and hi), with numpy.gradient's one-sided and central
/// differences and the spacing. Only rows whose estimate is within a relative kSlack of
/// the best are then recomputed with the double arithmetic of the full pass, which gives
/// its bits: the row holding the largest double |∇s| is always among them (bound below).
///
/// Bound. Let E(p) be the exact |∇s|² of voxel p in real arithmetic. The float estimate
/// is f(p) = E(p)·(hi − lo)²·(1 + φ), |φ| ≤ δf = 16·2⁻²⁴ (one rounding per difference,
/// square, weight and sum). The double value is D(p) = E(p) + ψ, |ψ| ≤ 16u·E(p) +
/// β·√E(p) with u = 2⁻⁵³ and β = 64u/h (h the smallest spacing of an axis of more than
/// one voxel): s is within 3.01u·s ≤ 3.01u of its exact value, so each component is
/// within 2.01u of itself plus 6.1u/h. If p* holds the largest D and b the largest f,
/// then E(p*) ≥ E(b)·(1 − 32u − 2β/√E(b)), so f(p*) ≥ (1 − kSlack)·f(b) whenever
/// 2β/√E(b) + 32u + 2.1δf ≤ kSlack; √E(b) ≥ √(f(b)/(1 + δf))/(hi − lo) is checked at
/// run time. Where the screen cannot hold to this (float64 voxels, a window float cannot
/// hold, an estimate that overflows or is so small that float underflow could matter,
/// weights beyond [1e-10, 1e10]) the full pass runs instead.
#include "core/voxel_passes.h"
#include "core/voxel_rows.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

namespace ibatm {

using namespace voxel_rows;

namespace {

constexpr double kUnitDouble = 0x1p-53, kUnitFloat = 0x1p-24;
constexpr double kFloatError = 16 * kUnitFloat;  // δf above
/// Rows whose estimate is at least (1 − kSlack)·(the best) are recomputed in double.
constexpr double kSlack = 1e-4;
/// Past this share of the rows the full pass is cheaper (a row recomputed alone
/// normalises up to five rows).
constexpr double kMostCandidates = 0.15;

/// Voxels as the screen sees them: NaN as lo (s = 0), clamped to [lo, hi].
template <class T>
void clampedRun(const T* v, size_t n, float lo, float hi, float* out)
{
#pragma omp simd
    for (size_t i = 0; i < n; ++i) {
        float x = float(v[i]);
        x = x == x ? x : lo;
        x = x < lo ? lo : x;
        x = x > hi ? hi : x;
        out[i] = x;
    }
}

/// The weights 1/d² of the squared differences along one axis: one-sided (d = h) and
/// central (d = 2h).
struct AxisWeights {
    float one = 0, two = 0;
};

/// The largest estimate of a row of n clamped voxels c, with its neighbour rows along y
/// and z (the row itself, with weight 0, along a one-voxel axis).
float rowEstimate(const float* c, size_t n, const AxisWeights& x, const float* yp, const float* ym, float wy,
                  const float* zp, const float* zm, float wz)
{
    auto yz = [&](size_t i) {
        const float dy = yp[i] - ym[i], dz = zp[i] - zm[i];
        return wy * (dy * dy) + wz * (dz * dz);
    };
    if (n == 1) return yz(0);
    const float d0 = c[1] - c[0], d1 = c[n - 1] - c[n - 2];
    float m = std::max(x.one * (d0 * d0) + yz(0), x.one * (d1 * d1) + yz(n - 1));
#pragma omp simd reduction(max : m)
    for (size_t i = 1; i < n - 1; ++i) {
        const float dx = c[i + 1] - c[i - 1], dy = yp[i] - ym[i], dz = zp[i] - zm[i];
        m = std::max(m, x.two * (dx * dx) + wy * (dy * dy) + wz * (dz * dz));
    }
    return m;
}

/// The estimate of every row (j, k), at j + ny·k.
template <class T>
std::vector<float> rowEstimates(const RawGrid& g, float lo, float hi, const AxisWeights (&w)[3])
{
    const auto d = g.dims;
    const size_t nx = size_t(d[0]), slab = size_t(d[0] * d[1]);
    const T* v = typedData<T>(g);
    std::vector<float> est(size_t(d[1] * d[2]));
    tbb::enumerable_thread_specific<std::vector<float>> rings;
    tbb::parallel_for(tbb::blocked_range<int64_t>(0, d[2], slabGrain(g)), [&](const tbb::blocked_range<int64_t>& r) {
        // A ring of three clamped slabs, as gradientRows() keeps normalised ones.
        auto& ring = rings.local();
        if (ring.size() < 3 * slab) ring.resize(3 * slab);
        int64_t held[3] = {-1, -1, -1};
        auto slabAt = [&](int64_t k) { return ring.data() + size_t(k % 3) * slab; };
        for (int64_t k = r.begin(); k < r.end(); ++k) {
            for (int64_t kk = std::max<int64_t>(0, k - 1); kk <= std::min(d[2] - 1, k + 1); ++kk)
                if (held[kk % 3] != kk) {
                    clampedRun(v + size_t(kk) * slab, slab, lo, hi, slabAt(kk));
                    held[kk % 3] = kk;
                }
            const Neighbours zn = d[2] > 1 ? neighbours(k, d[2]) : Neighbours{k, k, false};
            const float wz = d[2] > 1 ? (zn.central ? w[2].two : w[2].one) : 0.0f;
            const float* sk = slabAt(k);
            for (int64_t j = 0; j < d[1]; ++j) {
                const Neighbours yn = d[1] > 1 ? neighbours(j, d[1]) : Neighbours{j, j, false};
                const float wy = d[1] > 1 ? (yn.central ? w[1].two : w[1].one) : 0.0f;
                const size_t row = size_t(j) * nx;
                est[size_t(j + d[1] * k)] = rowEstimate(sk + row, nx, w[0], sk + size_t(yn.plus) * nx,
                                                         sk + size_t(yn.minus) * nx, wy, slabAt(zn.plus) + row,
                                                         slabAt(zn.minus) + row, wz);
            }
        }
    });
    return est;
}

template <class T>
std::optional<double> screened(const RawGrid& g, double lo, double hi)
{
    const float flo = float(lo), fhi = float(hi);
    if (!(std::isfinite(lo) && std::isfinite(hi) && hi > lo && double(flo) == lo && double(fhi) == hi)) return {};
    AxisWeights w[3];
    double hMin = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (g.dims[size_t(a)] == 1) continue;
        const double h = std::abs(g.spacing[size_t(a)]), one = 1.0 / (h * h), two = 0.25 * one;
        if (!(one <= 1e10 && two >= 1e-10)) return {};
        w[a] = {float(one), float(two)};
        hMin = std::min(hMin, h);
    }
    const std::vector<float> est = rowEstimates<T>(g, flo, fhi, w);
    const double best = *std::max_element(est.begin(), est.end());
    if (!(best <= std::numeric_limits<float>::max() && best >= 1e-20)) return {};
    const double range = (hi - lo) * (1 + 2 * kUnitDouble);
    const double gradient = std::sqrt(best / (1 + kFloatError)) / range * (1 - 2 * kUnitDouble);
    const double beta = 64 * kUnitDouble / hMin;
    if (!(2 * beta / gradient + 32 * kUnitDouble + 2.1 * kFloatError <= kSlack)) return {};

    const double threshold = (1 - kSlack) * best;
    std::vector<int64_t> rows;
    for (size_t r = 0; r < est.size(); ++r)
        if (double(est[r]) >= threshold) rows.push_back(int64_t(r));
    if (double(rows.size()) > kMostCandidates * double(est.size())) return {};

    RowScratchPerThread scratch;
    const size_t nx = size_t(g.dims[0]);
    const double max2 = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, rows.size(), 16), 0.0,
        [&](const tbb::blocked_range<size_t>& r, double m) {
            RowScratch& s = scratch.local();
            for (size_t c = r.begin(); c < r.end(); ++c) {
                gradientOfRow<T>(g, lo, hi, rows[c] % g.dims[1], rows[c] / g.dims[1], s);
                m = std::max(m, rowMax2(s.gx.data(), s.gy.data(), s.gz.data(), nx));
            }
            return m;
        },
        [](double a, double b) { return std::max(a, b); });
    return std::sqrt(max2);
}

}  // namespace

std::optional<double> screenedGradientMax(const RawGrid& grid, double lo, double hi)
{
    std::optional<double> g;
    dispatchType(grid.type, [&](auto tag) {
        using T = decltype(tag);
        if constexpr (!std::is_same_v<T, double>) g = screened<T>(grid, lo, hi);
    });
    return g;
}

double gradientMax(const RawGrid& grid, double lo, double hi)
{
    const std::optional<double> g = screenedGradientMax(grid, lo, hi);
    return g ? *g : gradientMaxOfEveryVoxel(grid, lo, hi);
}

}  // namespace ibatm
