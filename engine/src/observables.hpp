// Computing the observables of MODEL.md §8 from the state.
#pragma once

#include <vector>

#include "rods/observables.hpp"

namespace rods {

// Per-rod virial Σ_c r^{ic} ⊗ F^{ic} of rod–rod contacts, filled by the force loop on sampling
// steps, at the centres where the forces were evaluated.
struct VirialField {
  std::vector<double> x, z;                // centres at force evaluation
  std::vector<double> xx, xz, zx, zz;      // Σ r_α F_β
  std::vector<double> wall_fx;             // x-force of the walls on the rod
  void resize(std::size_t n) {
    for (auto* v : {&x, &z, &xx, &xz, &zx, &zz, &wall_fx}) v->assign(n, 0.0);
  }
};

// Stresses (global and grid) and wall forces from a virial field. Rods whose centre lies beyond
// the open ends (|z| > L, about to be removed) are outside 𝒱 and not counted.
void accumulate_stress(const Params& params, const VirialField& virial, Observables& out);

// Everything else, from the state at the end of the step.
void compute_state_observables(const Params& params, const WorldState& state, Observables& out);

}  // namespace rods
