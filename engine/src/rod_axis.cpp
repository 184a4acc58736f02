#include "rod_axis.hpp"

#include <cmath>
#include <cstdint>

#include "axis_kernel.hpp"
#include "axis_polynomial.hpp"
#include "rods/simd.hpp"

namespace rods {

Vec2 rod_axis(double theta) {
  if (!axis_polynomial_holds(theta)) return {std::cos(theta), std::sin(theta)};
  Vec2 u;
  axis_polynomial<double, std::uint64_t>(theta, u.x, u.z);
  return u;
}

void fill_rod_axes(const double* theta, std::size_t n, double* ux, double* uz, std::size_t stride) {
  std::size_t beyond = 0;
  switch (simd_level()) {
    case SimdLevel::kAvx512: beyond = rod_axes_avx512(theta, n, ux, uz, stride); break;
    case SimdLevel::kAvx2: beyond = rod_axes_avx2(theta, n, ux, uz, stride); break;
    case SimdLevel::kScalar:
      for (std::size_t i = 0; i < n; ++i) {
        const Vec2 u = rod_axis(theta[i]);
        ux[i * stride] = u.x;
        uz[i * stride] = u.z;
      }
      return;
  }
  if (beyond == 0) return;
  for (std::size_t i = 0; i < n; ++i) {
    if (axis_polynomial_holds(theta[i])) continue;
    const Vec2 u = rod_axis(theta[i]);  // the C library's values there
    ux[i * stride] = u.x;
    uz[i * stride] = u.z;
  }
}

}  // namespace rods
