/// @file select_bits.h
/// @brief A branch-free select for the lane loops.
///
/// `lane = on ? new : lane` in a `#pragma omp simd` loop becomes a conditional store,
/// which GCC vectorises only where the ISA has masked stores (AVX-512): on AVX2 the
/// whole loop stays scalar (the compositing loop took 10 % of an AVX2 render). A
/// bitwise select of the values is vectorised on any width, and picks exactly one
/// operand, so an unwritten (even NaN) entry on the unselected side never leaks in.
#pragma once

#include <bit>
#include <cstdint>

namespace ibatm {

/// All ones where `on`, for selectBits.
inline int32_t laneMask(bool on) { return -int32_t(on); }

/// x where mask is all ones, y where it is 0.
inline float selectBits(int32_t mask, float x, float y)
{
    return std::bit_cast<float>((std::bit_cast<int32_t>(x) & mask) | (std::bit_cast<int32_t>(y) & ~mask));
}

}  // namespace ibatm
