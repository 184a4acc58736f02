// Helpers for building small, exactly specified colonies in tests.
#pragma once

#include <cmath>
#include <vector>

#include "rods/params.hpp"
#include "rods/world.hpp"

namespace rods::testing {

// A rod at rest that will not divide (ℓ_m far above l) unless told otherwise.
inline Rod make_rod(std::int64_t id, double x, double z, double theta, double length,
                    double growth_rate = 0.0, double division_length = 1e6) {
  Rod r;
  r.id = id;
  r.x = x;
  r.z = z;
  r.theta = theta;
  r.length = length;
  r.growth_rate = growth_rate;
  r.division_length = division_length;
  return r;
}

inline WorldState make_state(const std::vector<Rod>& rods) {
  WorldState s;
  for (const Rod& r : rods) s.rods.push_back(r);
  s.next_id = rods.empty() ? 0 : rods.back().id + 1;
  s.next_sample_index = 1;
  return s;
}

// Parameters for isolated-body tests: a wide channel so walls are far, no noise.
inline Params open_space(double width = 1000.0, double length = 1000.0) {
  Params p;
  p.Lx = width;
  p.Lz = length;
  p.growth_rate_cv = 0.0;
  p.division_length_cv = 0.0;
  p.division_kick_tip = 0.0;
  return p;
}

// A 20 × 20 channel: it fills by t ≈ 3 (≈ 65 rods), then rods divide and leave every time unit,
// at ≈ 25 time units per wall second on one core.
inline Params small_channel() {
  Params p;
  p.Lx = 20.0;
  p.Lz = 20.0;
  return p;
}

// Kinetic energy ½ m v² + ½ I ω² with the engine's mass model.
inline double kinetic_energy(const World& w) {
  const RodStore& r = w.state().rods;
  double e = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double m = r.length[i];  // line mass model, ρ_l = 1
    const double inertia = m * r.length[i] * r.length[i] / 12.0;
    e += 0.5 * m * (r.vx[i] * r.vx[i] + r.vz[i] * r.vz[i]) + 0.5 * inertia * r.omega[i] * r.omega[i];
  }
  return e;
}

}  // namespace rods::testing
