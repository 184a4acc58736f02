// Shape and inertia of one rod from its length (MODEL.md §1).
#pragma once

#include <numbers>

#include "rods/params.hpp"

namespace rods {

// Tip-to-tip extent: l itself when the length includes the caps, else l + d.
inline double tip_to_tip(double length, bool includes_caps) {
  return includes_caps ? length : length + 1.0;
}

// Half-length h of the axis segment: h = (l − d)/2 with caps included, else l/2.
inline double half_length(double length, bool includes_caps) {
  return includes_caps ? 0.5 * (length - 1.0) : 0.5 * length;
}

// m = ρ_l l with ρ_l = 1, or the spherocylinder volume (π/4)(T − 1/3) at unit density.
inline double rod_mass(double length, const Params& p) {
  if (p.mass_model == MassModel::kLine) return length;
  return 0.25 * std::numbers::pi * (tip_to_tip(length, p.length_includes_caps) - 1.0 / 3.0);
}

// I = m l²/12 (MODEL.md §1).
inline double rod_inertia(double mass, double length) { return mass * length * length / 12.0; }

// Area of the capsule in the plane: (T − d)d + πd²/4.
inline double capsule_area(double length, bool includes_caps) {
  return tip_to_tip(length, includes_caps) - 1.0 + 0.25 * std::numbers::pi;
}

}  // namespace rods
