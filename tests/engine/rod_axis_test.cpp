// rod_axis (rod_axis.hpp): the engine's own (cos θ, sin θ) is within a few ulp of the C library's
// over the angles a rod can take, exactly a unit vector to rounding, periodic and odd/even as
// cosine and sine are, and every instruction-set path gives the scalar bits.
#include "rod_axis.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "rods/simd.hpp"

namespace rods {
namespace {

// Distance in units of the last place, with the absolute floor 2⁻⁵³ near the zeros of cos and
// sin (where a relative measure says nothing: the reduced argument carries ~2⁻⁵³ θ of error).
double ulps(double got, double want) {
  const double unit = std::max(std::ldexp(1.0, -53), std::fabs(want) * std::ldexp(1.0, -52));
  return std::fabs(got - want) / unit;
}

std::vector<double> angles() {
  std::vector<double> out;
  // Dense over a few turns (rods live here), then sparse out to the polynomial's bound.
  for (int i = -200000; i <= 200000; ++i) out.push_back(i * 1.0e-4 * std::numbers::pi);
  for (double t = 20.0; t < 1.0e6; t *= 1.37) {
    out.push_back(t);
    out.push_back(-t);
  }
  // Quadrant edges, where the reduction picks k and the sign bits.
  for (int k = -40; k <= 40; ++k) {
    const double edge = k * 0.25 * std::numbers::pi;
    out.push_back(edge);
    out.push_back(std::nextafter(edge, 1e300));
    out.push_back(std::nextafter(edge, -1e300));
  }
  out.push_back(0.0);
  out.push_back(-0.0);
  out.push_back(1e-300);
  return out;
}

TEST(RodAxis, WithinAFewUlpOfTheCLibrary) {
  double worst = 0.0;
  for (const double t : angles()) {
    const Vec2 u = rod_axis(t);
    // Measured (4×10⁶ angles): at most 1.0 ulp for |θ| < 10 — a rod's angles — and 1.4 out to
    // the bound, where the reduced argument's own error (|θ|·2⁻¹¹³ and the rounding of θ − kP₁)
    // shows. Allowed with a margin: 1.5 and 3.
    const double allowed = std::fabs(t) < 10.0 ? 1.5 : 3.0;
    EXPECT_LE(ulps(u.x, std::cos(t)), allowed) << "cos at θ = " << t;
    EXPECT_LE(ulps(u.z, std::sin(t)), allowed) << "sin at θ = " << t;
    worst = std::max({worst, ulps(u.x, std::cos(t)), ulps(u.z, std::sin(t))});
  }
  EXPECT_GT(worst, 0.0) << "the polynomial is not the library: some angle must differ";
}

TEST(RodAxis, UnitLengthEvenCosineOddSine) {
  for (const double t : angles()) {
    const Vec2 u = rod_axis(t);
    EXPECT_NEAR(u.x * u.x + u.z * u.z, 1.0, 4e-16) << t;
    const Vec2 m = rod_axis(-t);
    EXPECT_EQ(m.x, u.x) << "cos(−θ) = cos θ exactly at " << t;
    EXPECT_EQ(m.z, -u.z) << "sin(−θ) = −sin θ exactly at " << t;
  }
  // Exact special values: the reduction leaves r = 0 at θ = 0, and the quadrant flips only signs.
  EXPECT_EQ(rod_axis(0.0).x, 1.0);
  EXPECT_EQ(rod_axis(0.0).z, 0.0);
  const Vec2 half_turn = rod_axis(std::numbers::pi);
  EXPECT_EQ(half_turn.x, -1.0);
  EXPECT_NEAR(half_turn.z, 0.0, 2e-16);
}

TEST(RodAxis, BeyondTheBoundTheCLibraryAndNonFiniteStaysNonFinite) {
  for (const double t : {1.0e6 + 1.0, -3.0e7, 1.0e12}) {
    EXPECT_EQ(rod_axis(t).x, std::cos(t)) << t;
    EXPECT_EQ(rod_axis(t).z, std::sin(t)) << t;
  }
  EXPECT_TRUE(std::isnan(rod_axis(std::numeric_limits<double>::quiet_NaN()).x));
  EXPECT_TRUE(std::isnan(rod_axis(std::numeric_limits<double>::infinity()).z));
}

// Every supported instruction set fills the same bits as rod_axis, at every length (full
// vectors and the scalar tail), through a stride, and beyond the bound.
TEST(RodAxis, EveryInstructionSetGivesTheScalarBits) {
  std::vector<double> theta = angles();
  theta.push_back(2.0e6);  // beyond the bound, inside a vector
  theta.push_back(-5.0e9);
  const SimdLevel chosen = simd_level();
  int levels = 0;
  for (const SimdLevel level : {SimdLevel::kScalar, SimdLevel::kAvx2, SimdLevel::kAvx512}) {
    if (!simd_supported(level)) continue;
    levels += 1;
    set_simd(level);
    for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{4},
                                std::size_t{7}, std::size_t{8}, std::size_t{13}, theta.size()}) {
      constexpr std::size_t kStride = 3;
      std::vector<double> out(kStride * n + 2, -7.0);
      fill_rod_axes(theta.data() + (theta.size() - n), n, out.data(), out.data() + 1, kStride);
      for (std::size_t i = 0; i < n; ++i) {
        const Vec2 u = rod_axis(theta[theta.size() - n + i]);
        ASSERT_EQ(std::bit_cast<std::uint64_t>(out[kStride * i]), std::bit_cast<std::uint64_t>(u.x))
            << simd_name(level) << " n " << n << " i " << i;
        ASSERT_EQ(std::bit_cast<std::uint64_t>(out[kStride * i + 1]),
                  std::bit_cast<std::uint64_t>(u.z))
            << simd_name(level) << " n " << n << " i " << i;
        ASSERT_EQ(out[kStride * i + 2], -7.0) << "wrote between the strided entries";
      }
    }
  }
  set_simd(chosen);
  EXPECT_GE(levels, 1);
}

}  // namespace
}  // namespace rods
