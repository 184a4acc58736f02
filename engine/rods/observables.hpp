// The observables of MODEL.md §8, computed by the engine on the sampling interval.
#pragma once

#include <cstdint>
#include <vector>

#include "rods/params.hpp"
#include "rods/world_state.hpp"

namespace rods {

struct Stress {
  double xx = 0, zz = 0, xz = 0, zx = 0;   // [mass/time²] (2-D stress: force per length)
};

struct Observables {
  std::int64_t step = 0;
  double time = 0.0;
  double mu = 0.0;                  // the drag in force at this sample (it changes live)

  std::int64_t n_rods = 0;
  std::int64_t exits_low = 0, exits_high = 0;   // cumulative
  std::int64_t divisions = 0;                   // cumulative
  double mean_length = 0.0;         // [d]
  double packing_fraction = 0.0;    // capsule area / (Lx Lz)

  // Nematic order: Q = [⟨cos 2φ⟩² + ⟨sin 2φ⟩²]^{1/2}, φ the angle to the z axis.
  double Q = 0.0;
  double director_angle = 0.0;      // of the director from the z axis, in (−π/2, π/2] [rad]
  double nematic_xx = 0.0;          // ⟨u_x u_x − 1/2⟩; ⟨u_z u_z − 1/2⟩ = −nematic_xx
  double nematic_xz = 0.0;          // ⟨u_x u_z⟩

  // Virial stress of rod–rod contacts over the channel, σ = (1/(2𝒱)) Σ_i Σ_c r^{ic} ⊗ F^{ic}
  // ("paper"); Love–Weber is twice it. Pressures P_x = −σ_xx, P_z = −σ_zz of the paper stress.
  Stress sigma_paper;
  Stress sigma_love;
  double pressure_x = 0.0, pressure_z = 0.0;
  double wall_force_low = 0.0;      // x-force of the rods on the wall at x = −Lx/2 (≤ 0)
  double wall_force_high = 0.0;     // x-force of the rods on the wall at x = +Lx/2 (≥ 0)
  double max_overlap = 0.0;         // largest rod–rod or rod–wall δ in the step [d]

  // Columns: median and quartiles over lines z = const, 1 apart, |z| < L − ℓ0.
  double n_columns = 0.0, n_columns_q1 = 0.0, n_columns_q3 = 0.0;
  std::vector<double> column_z;               // position of each counting line [d]
  std::vector<std::int64_t> column_counts;    // rods whose capsule crosses each line

  // Local paper stress on a grid, rods assigned by centre; row-major [iz][ix], nz × nx.
  std::int64_t grid_nx = 0, grid_nz = 0;
  std::vector<double> field_xx, field_zz, field_xz;
  std::vector<std::int64_t> field_count;      // rods per cell, by centre (those counted in σ)

  // Velocity profile in z bins across [−L, L]: mean v_z, v_x and rod count per bin.
  std::vector<double> profile_z, profile_vz, profile_vx;
  std::vector<std::int64_t> profile_count;
};

}  // namespace rods
