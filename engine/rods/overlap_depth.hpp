// How deep a rod overlaps its neighbours and the side walls, from geometry alone (no forces):
// the overlap δ of MODEL.md §3 (two capsules of diameter d = 1) and §4 (a cap's virtual sphere
// against the nearer wall). The contact laws, the division kick's room check and the growth
// arrest all measure overlaps through these, so the definitions exist once.
#pragma once

#include <algorithm>
#include <cmath>

#include "rods/contact_geometry.hpp"

namespace rods {

// δ = d/2 − (Lx/2 − |x|) of a virtual sphere centred at abscissa x; positive when touching.
inline double sphere_wall_overlap(double x, double half_width) {
  return 0.5 - (half_width - std::fabs(x));
}

// δ = d − Dist of two capsules from the closest points of their axes; 0 when they do not touch.
inline double capsule_overlap(const Segment& a, const Segment& b) {
  const double dist2 = closest_points(a, b).distance2;
  return dist2 < 1.0 ? 1.0 - std::sqrt(dist2) : 0.0;
}

// The deeper of a rod's two cap spheres against the side walls (may be negative: apart).
inline double rod_wall_overlap(const Segment& rod, double half_width) {
  return std::max(sphere_wall_overlap(rod.centre.x - rod.half_length * rod.axis.x, half_width),
                  sphere_wall_overlap(rod.centre.x + rod.half_length * rod.axis.x, half_width));
}

}  // namespace rods
