// A rod's unit axis u = (cos θ, sin θ) as the engine computes it everywhere the dynamics needs it
// (contact bodies, division, the reach of a kicked daughter, the recorder's axes): by the
// polynomial of axis_polynomial.hpp, the same bits on every path and with every libm.
#pragma once

#include <cstddef>

#include "rods/vec2.hpp"

namespace rods {

// (cos θ, sin θ); the C library's values for |θ| beyond kAxisPolynomialBound.
Vec2 rod_axis(double theta);

// For i < n: ux[i·stride] = cos θ_i and uz[i·stride] = sin θ_i, exactly rod_axis(θ_i), several
// rods at a time with the instruction set rods/simd.hpp selects.
void fill_rod_axes(const double* theta, std::size_t n, double* ux, double* uz, std::size_t stride);

}  // namespace rods
