// Built twice: RODS_KERNEL_LANES = 4 with -mavx2 (rod_axes_avx2) and 8 with -mavx512f
// (rod_axes_avx512). See axis_kernel.hpp for the bit-identity argument.
#include "axis_kernel.hpp"

#include <cstdint>
#include <cstring>

#include "kernel_lanes.hpp"

namespace rods {
namespace {

using kernel_lanes::Vd;
using kernel_lanes::Vu;
using kernel_lanes::W;

// The lane-wise bit casts axis_polynomial needs, declared before it so that its template finds
// them (vector types have no namespace for argument-dependent lookup).
inline Vu axis_bits(Vd v) { return reinterpret_cast<Vu>(v); }
inline Vd axis_real(Vu b) { return reinterpret_cast<Vd>(b); }

}  // namespace
}  // namespace rods

#include "axis_polynomial.hpp"

namespace rods {
namespace {

std::size_t rod_axes(const double* theta, std::size_t n, double* ux, double* uz, std::size_t stride) {
  std::size_t beyond = 0;
  auto count_beyond = [&](double t) {
    if (!axis_polynomial_holds(t)) beyond += 1;
  };
  std::size_t i = 0;
  for (; i + W <= n; i += W) {
    Vd t;
    std::memcpy(&t, theta + i, sizeof t);
    Vd c, s;
    axis_polynomial<Vd, Vu>(t, c, s);
    for (int l = 0; l < W; ++l) {
      ux[(i + l) * stride] = c[l];
      uz[(i + l) * stride] = s[l];
      count_beyond(t[l]);
    }
  }
  for (; i < n; ++i) {
    double c, s;
    axis_polynomial<double, std::uint64_t>(theta[i], c, s);
    ux[i * stride] = c;
    uz[i * stride] = s;
    count_beyond(theta[i]);
  }
  return beyond;
}

}  // namespace

#if RODS_KERNEL_LANES == 8
std::size_t rod_axes_avx512(const double* theta, std::size_t n, double* ux, double* uz,
                            std::size_t stride) {
  return rod_axes(theta, n, ux, uz, stride);
}
#else
std::size_t rod_axes_avx2(const double* theta, std::size_t n, double* ux, double* uz,
                          std::size_t stride) {
  return rod_axes(theta, n, ux, uz, stride);
}
#endif

}  // namespace rods
