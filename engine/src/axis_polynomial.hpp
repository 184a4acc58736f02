// A rod's unit axis (cos θ, sin θ) by the engine's own polynomial, not the C library's sincos:
//
// - the same bits at every lane width: axis_kernel.cpp evaluates this one template on 4- or
//   8-lane vectors, and each lane performs exactly the IEEE operations of the scalar call (only
//   +, −, ×, a compare-and-select and sign-bit flips; no FMA under -ffp-contract=off), so the
//   per-rod phase runs several rods at once and still gives the scalar bits (MODEL.md §6);
// - the same bits whatever libm the binary is run against: glibc's sincos is not specified to
//   the bit and has changed between releases.
//
// Method (a textbook one): k = nearest integer to θ·2/π by the 1.5·2⁵² rounding trick, reduced
// argument r = θ − k·π/2 with π/2 split in three parts (Cody and Waite) — the first two have 30
// significant bits, so k·P₁ and k·P₂ are exact for |k| < 2²³ — then the Taylor series of sin r
// to r¹⁵ and of cos r to r¹⁶ on |r| ≤ π/4 (truncation below 7×10⁻¹⁷, under half an ulp of the
// results), and the quadrant k mod 4 from the low bits of the rounded sum. Valid for
// |θ| ≤ kAxisPolynomialBound; callers take the C library's values beyond (never reached by a rod
// in practice: a rod turns by a few radians in a run).
//
// Internal linkage on purpose: the file is built with different instruction sets, and an inline
// function with external linkage could be merged across them by the linker.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>

namespace rods {
namespace {

constexpr double kAxisPolynomialBound = 1.0e6;  // [rad]; |k| < 6.4×10⁵ < 2²³

// Whether θ is within the bound (false for NaN and ±∞): elsewhere the callers take the C library.
inline bool axis_polynomial_holds(double theta) {
  return theta <= kAxisPolynomialBound && theta >= -kAxisPolynomialBound;
}

// The bits of a double (or of each lane) and back.
inline std::uint64_t axis_bits(double v) { return std::bit_cast<std::uint64_t>(v); }
inline double axis_real(std::uint64_t b) { return std::bit_cast<double>(b); }

// c₀ x^{N−1} + … + c_{N−1} by Horner's rule, in this order of operations on every path.
template <class V, std::size_t N>
inline V axis_horner(V x, const double (&c)[N]) {
  V sum = x * c[0] + c[1];
  for (std::size_t i = 2; i < N; ++i) sum = sum * x + c[i];
  return sum;
}

// cos θ and sin θ for V = double (M = std::uint64_t) or a GCC vector of doubles (M the unsigned
// 64-bit vector of as many lanes), with axis_bits / axis_real overloads for V and M.
template <class V, class M>
inline void axis_polynomial(V theta, V& cos_out, V& sin_out) {
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kRound = 0x1.8p52;            // 1.5·2⁵²: adding it rounds to an integer
  constexpr double kP1 = 0x1.921fb54p+0;         // π/2 = P₁ + P₂ + P₃ to 2⁻¹¹³
  constexpr double kP2 = 0x1.10b46118p-30;
  constexpr double kP3 = 0x1.313198a2e037p-61;
  // ±1/n!, each the correctly rounded double (1/n! for n ≤ 16 by one exact-operand division),
  // highest power first: sin r = r + r³ S(r²), cos r = 1 + r² C(r²).
  constexpr double kSine[] = {-1.0 / 1307674368000.0, 1.0 / 6227020800.0, -1.0 / 39916800.0,
                              1.0 / 362880.0,         -1.0 / 5040.0,      1.0 / 120.0,
                              -1.0 / 6.0};
  constexpr double kCosine[] = {1.0 / 20922789888000.0, -1.0 / 87178291200.0, 1.0 / 479001600.0,
                                -1.0 / 3628800.0,       1.0 / 40320.0,        -1.0 / 720.0,
                                1.0 / 24.0,             -1.0 / 2.0};
  const V rounded = theta * kTwoOverPi + kRound;
  const V k = rounded - kRound;
  const M quadrant = axis_bits(rounded) & 3u;  // k mod 4 (1.5·2⁵² is a multiple of 4)
  const V r = ((theta - k * kP1) - k * kP2) - k * kP3;
  const V r2 = r * r;
  const V sin_r = r + (r * r2) * axis_horner(r2, kSine);
  const V cos_r = axis_horner(r2, kCosine) * r2 + 1.0;
  // θ = r + kπ/2: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s) for k mod 4 = 0, 1, 2, 3.
  const auto odd = (quadrant & 1u) != 0u;
  const V sin_pick = odd ? cos_r : sin_r;
  const V cos_pick = odd ? sin_r : cos_r;
  sin_out = axis_real(axis_bits(sin_pick) ^ ((quadrant & 2u) << 62));
  cos_out = axis_real(axis_bits(cos_pick) ^ (((quadrant + 1u) & 2u) << 62));
}

}  // namespace
}  // namespace rods
