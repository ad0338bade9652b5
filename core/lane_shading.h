/// @file lane_shading.h
/// @brief Opacity correction and Blinn–Phong shading (MODEL.md §4) of a block's rows,
/// 16 lanes (rays) at a time: the fast path's classification after the transfer function.
///
/// The formulas are correctOpacity() and Shading::apply() (transfer_function.h), operation
/// for operation, except for the two powers (LanePower: a square root, multiplications,
/// or a vector powf: glibc's libmvec on x86-64, which core/CMakeLists.txt links, at most
/// 4 ulp from the correctly rounded power; std::pow elsewhere). A row none of whose rays
/// has a sample with opacity costs one comparison.
#pragma once

#include "core/transfer_function.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#if defined(__x86_64__) && defined(__GLIBC__) && (defined(__AVX512F__) || defined(__AVX2__))
#define IBATM_LIBMVEC 1
#include <immintrin.h>
// glibc's vector powf (libmvec), declared by <math.h> only under -ffast-math.
extern "C" __m512 _ZGVeN16vv_powf(__m512, __m512);
extern "C" __m256 _ZGVdN8vv_powf(__m256, __m256);
#endif

namespace ibatm {

inline constexpr int kShadingLanes = 16;

/// out[l] = x[l]^y[l], l < 16.
inline void powLanes(const float* x, const float* y, float* out)
{
#if defined(IBATM_LIBMVEC) && defined(__AVX512F__)
    _mm512_storeu_ps(out, _ZGVeN16vv_powf(_mm512_loadu_ps(x), _mm512_loadu_ps(y)));
#elif defined(IBATM_LIBMVEC) && defined(__AVX2__)
    _mm256_storeu_ps(out, _ZGVdN8vv_powf(_mm256_loadu_ps(x), _mm256_loadu_ps(y)));
    _mm256_storeu_ps(out + 8, _ZGVdN8vv_powf(_mm256_loadu_ps(x + 8), _mm256_loadu_ps(y + 8)));
#else
    for (int l = 0; l < kShadingLanes; ++l) out[l] = std::pow(x[l], y[l]);
#endif
}

/// x^y for 16 lanes with one exponent y ≥ 0: a square root at y = 1/2 (the explorer's
/// and the CT configs' step), multiplications at a whole y up to 32 (Blinn–Phong's
/// shininess; within 16 ulp, as each squaring doubles the error before it), else
/// powLanes. A third of the shaded engine CT's render went into powf before.
class LanePower {
public:
    explicit LanePower(float y = 1.0f)
    {
        for (float& v : mY) v = y;
        if (y == 0.5f) {
            mKind = Kind::Sqrt;
        } else if (y >= 0.0f && y <= 32.0f && y == std::floor(y)) {
            mKind = Kind::Whole;
            mWhole = int(y);
        }
    }
    /// Per-lane exponents (powLanes), for a packet whose rays differ.
    void setLanes(const float* y)
    {
        for (int l = 0; l < kShadingLanes; ++l) mY[l] = y[l];
        mKind = Kind::General;
    }

    void operator()(const float* __restrict x, float* __restrict out) const
    {
        switch (mKind) {
        case Kind::Sqrt:
#pragma omp simd
            for (int l = 0; l < kShadingLanes; ++l) out[l] = std::sqrt(x[l]);
            return;
        case Kind::Whole: {
#if defined(IBATM_LIBMVEC) && defined(__AVX512F__)
            // In registers: through the arrays below, each squaring went through memory
            // (cosine^20 took two fifths of a shaded row). The same multiplications.
            __m512 b = _mm512_loadu_ps(x), p = _mm512_set1_ps(1.0f);
            for (int n = mWhole; n > 0; n >>= 1) {
                if (n & 1) p = _mm512_mul_ps(p, b);
                if (n > 1) b = _mm512_mul_ps(b, b);
            }
            _mm512_storeu_ps(out, p);
#elif defined(IBATM_LIBMVEC) && defined(__AVX2__)
            __m256 b0 = _mm256_loadu_ps(x), b1 = _mm256_loadu_ps(x + 8);
            __m256 p0 = _mm256_set1_ps(1.0f), p1 = p0;
            for (int n = mWhole; n > 0; n >>= 1) {
                if (n & 1) p0 = _mm256_mul_ps(p0, b0), p1 = _mm256_mul_ps(p1, b1);
                if (n > 1) b0 = _mm256_mul_ps(b0, b0), b1 = _mm256_mul_ps(b1, b1);
            }
            _mm256_storeu_ps(out, p0);
            _mm256_storeu_ps(out + 8, p1);
#else
            alignas(64) float b[kShadingLanes];
#pragma omp simd
            for (int l = 0; l < kShadingLanes; ++l) out[l] = 1.0f, b[l] = x[l];
            for (int n = mWhole; n > 0; n >>= 1) {
                const bool odd = n & 1, more = n > 1;
#pragma omp simd
                for (int l = 0; l < kShadingLanes; ++l) {
                    if (odd) out[l] *= b[l];
                    if (more) b[l] *= b[l];
                }
            }
#endif
            return;
        }
        case Kind::General: powLanes(x, mY, out); return;
        }
    }

private:
    enum class Kind { Sqrt, Whole, General };
    Kind mKind = Kind::General;
    int mWhole = 0;
    alignas(64) float mY[kShadingLanes];
};

/// A packet's per-ray constants for correcting and shading its rows.
struct LaneShading {
    alignas(64) float exponent[kShadingLanes];  ///< Δ/Δ0 of each lane's ray (1: no correction)
    alignas(64) float light[3][kShadingLanes];  ///< the unit vector to the eye, per lane
    float ambient = 0, diffuse = 0, specular = 0;
    bool correct = false;  ///< some lane's exponent is not 1
    bool shade = false;
    LanePower correction, highlight;  ///< (1 − a)^exponent, cosine^shininess

    LaneShading(const Shading& s, bool shadeOn)
        : ambient(float(s.ambient)), diffuse(float(s.diffuse)), specular(float(s.specular)), shade(shadeOn)
        , highlight(float(s.shininess))
    {
        for (int l = 0; l < kShadingLanes; ++l) {
            exponent[l] = 1.0f;
            light[0][l] = light[1][l] = light[2][l] = 0.0f;
        }
    }
    /// Lane l's ray: its Δ/Δ0 and view direction. Lanes 0 … n − 1 set, finish(n).
    void setLane(int l, float exp, const std::array<double, 3>& dirWorld)
    {
        exponent[l] = exp;
        correct = correct || exp != 1.0f;
        for (int a = 0; a < 3; ++a) light[a][l] = float(-dirWorld[a]);
    }
    /// Idle lanes n … 15 take lane 0's exponent; one power for all lanes where they agree.
    void finish(int n)
    {
        for (int l = n; l < kShadingLanes; ++l) exponent[l] = exponent[0];
        bool uniform = true;
        for (int l = 1; l < kShadingLanes; ++l) uniform = uniform && exponent[l] == exponent[0];
        if (uniform)
            correction = LanePower(exponent[0]);
        else
            correction.setLanes(exponent);
    }

    /// One row: a[l] corrected, then the C colour channels c[k][l] shaded where a[l] ≠ 0
    /// (g: the components of ∇s/G, any scale).
    template <int C>
    void row(float* __restrict a, float* const* c, const float* __restrict gx, const float* __restrict gy,
             const float* __restrict gz) const
    {
        int any = 0;  // a vector reduction: as a bool, 16 scalar compares (a tenth of the row)
#pragma omp simd reduction(| : any)
        for (int l = 0; l < kShadingLanes; ++l) any |= a[l] != 0.0f;
        if (!any) return;  // nothing to correct (0 stays 0) or shade
        alignas(64) float base[kShadingLanes], power[kShadingLanes];
        if (correct) {
            // correctOpacity(a, e): a at e = 1, 1 at a ≥ 1, else 1 − (1 − a)^e.
#pragma omp simd
            for (int l = 0; l < kShadingLanes; ++l) base[l] = 1.0f - a[l];
            correction(base, power);
#pragma omp simd
            for (int l = 0; l < kShadingLanes; ++l) {
                const float corrected = a[l] >= 1.0f ? 1.0f : 1.0f - power[l];
                a[l] = exponent[l] == 1.0f || a[l] == 0.0f ? a[l] : corrected;
            }
        }
        if (!shade) return;
        alignas(64) float lambert[kShadingLanes];
#pragma omp simd
        for (int l = 0; l < kShadingLanes; ++l) {
            const float n2 = gx[l] * gx[l] + gy[l] * gy[l] + gz[l] * gz[l];
            const float dot = gx[l] * light[0][l] + gy[l] * light[1][l] + gz[l] * light[2][l];
            const float cosine = std::min(1.0f, std::abs(dot) / std::sqrt(n2));
            const bool lit = n2 > 0.0f;
            lambert[l] = lit ? cosine : 1.0f;
            base[l] = lit ? cosine : 0.0f;  // no highlight without a normal (power[l] unused)
        }
        highlight(base, power);
#pragma omp simd
        for (int l = 0; l < kShadingLanes; ++l) {
            const float n2 = gx[l] * gx[l] + gy[l] * gy[l] + gz[l] * gz[l];
            const float spec = n2 > 0.0f ? specular * power[l] : 0.0f;
            const float k = ambient + diffuse * lambert[l];
            const bool on = a[l] != 0.0f;
            for (int ch = 0; ch < C; ++ch) c[ch][l] = on ? c[ch][l] * k + spec : c[ch][l];
        }
    }
};

}  // namespace ibatm
