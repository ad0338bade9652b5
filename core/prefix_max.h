/// @file prefix_max.h
/// @brief The running-maximum measures' δ for a whole segment, 16 samples at a time.
///
/// δ_i = max(0, v_i − max_{j<i} v_j) has a loop-carried maximum; a log-step prefix
/// maximum over 16-wide vectors removes it. Maxima are exact and each δ subtracts the
/// same two floats as the per-sample loop, so the result has the same bits.
#pragma once

#include <algorithm>
#include <cstring>
#include <limits>

namespace ibatm {

/// Adds w·δ_i to sum[i] for i < n and advances runMax. When `starts` (the segment
/// begins the ray), δ_0 = 0 and the running maximum starts at v_0.
inline void prefixMaxDeltas(const float* v, int n, float w, bool starts, float& runMax, float* sum)
{
    using V16 = float __attribute__((vector_size(64)));
    constexpr float kLow = -std::numeric_limits<float>::infinity();
    const V16 low = {kLow, kLow, kLow, kLow, kLow, kLow, kLow, kLow,
                     kLow, kLow, kLow, kLow, kLow, kLow, kLow, kLow};
    float carry = starts && n > 0 ? v[0] : runMax;
    for (int c = 0; c < n; c += 16) {
        const int m = std::min(16, n - c);
        V16 x = low;
        std::memcpy(&x, v + c, sizeof(float) * size_t(m));
        // Inclusive prefix maximum within the chunk, in four shift-and-max steps.
        // (No helper function: one returning a 64-byte vector warns where AVX-512 is off.)
        V16 p = x, q;
        q = __builtin_shufflevector(p, low, 16, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14);
        p = p > q ? p : q;
        q = __builtin_shufflevector(p, low, 16, 16, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13);
        p = p > q ? p : q;
        q = __builtin_shufflevector(p, low, 16, 16, 16, 16, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11);
        p = p > q ? p : q;
        q = __builtin_shufflevector(p, low, 16, 16, 16, 16, 16, 16, 16, 16, 0, 1, 2, 3, 4, 5, 6, 7);
        p = p > q ? p : q;
        V16 in = {carry, carry, carry, carry, carry, carry, carry, carry,
                  carry, carry, carry, carry, carry, carry, carry, carry};
        const V16 inclusive = p > in ? p : in;
        // The maximum before each sample: shift by one, the carry entering lane 0.
        const V16 before = __builtin_shufflevector(inclusive, in, 16, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14);
        const V16 d = x - before;
        const V16 zero = {};
        const V16 delta = d > zero ? d : zero;
        for (int i = 0; i < m; ++i) sum[c + i] += w * delta[i];
        carry = inclusive[m - 1];
    }
    runMax = carry;
}

}  // namespace ibatm
