// The rods' unit axes from their angles, several rods at a time (SIMD): axis_kernel.cpp built once
// per instruction set (-mavx2: 4 lanes, -mavx512f: 8) and chosen at run time (rods/simd.hpp). Each
// lane evaluates axis_polynomial.hpp exactly as the scalar path does, so every path gives the
// same bits (rod_axis.hpp is the entry point and the reference).
//
// Plain data only: these translation units are built with wider instruction sets and must not
// emit any inline function that the rest of the program could link to.
#pragma once

#include <cstddef>

namespace rods {

// For i < n: ux[i·stride] = cos θ_i, uz[i·stride] = sin θ_i by the polynomial. Returns how many
// θ_i lie beyond kAxisPolynomialBound (or are not finite): the caller replaces those.
std::size_t rod_axes_avx2(const double* theta, std::size_t n, double* ux, double* uz,
                          std::size_t stride);
std::size_t rod_axes_avx512(const double* theta, std::size_t n, double* ux, double* uz,
                            std::size_t stride);

}  // namespace rods
