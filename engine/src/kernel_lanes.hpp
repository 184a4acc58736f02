// The vector types of the SIMD kernels (candidate_kernel.cpp, axis_kernel.cpp): each file is
// built once per instruction set with RODS_KERNEL_LANES = 4 (-mavx2) or 8 (-mavx512f).
#pragma once

#ifndef RODS_KERNEL_LANES
#error "RODS_KERNEL_LANES must be 4 or 8"
#endif

namespace rods::kernel_lanes {

constexpr int W = RODS_KERNEL_LANES;
typedef double Vd __attribute__((vector_size(8 * W)));              // W doubles
typedef long long Vm __attribute__((vector_size(8 * W)));           // W lane masks (−1 or 0)
typedef unsigned long long Vu __attribute__((vector_size(8 * W)));  // W 64-bit patterns

}  // namespace rods::kernel_lanes
