// The contact law of MODEL.md §3–4 as small pure evaluators: geometry and velocities in, force
// out. The rod–rod, rod–wall and test code all call these, so the equation exists once.
#pragma once

#include <cmath>

#include "rods/contact_geometry.hpp"
#include "rods/overlap_depth.hpp"
#include "rods/vec2.hpp"

namespace rods {

struct ContactLaw {
  double k_n;        // Hertz stiffness
  double gamma_n;    // normal damping
  double gamma_t;    // tangential damping
  double friction;   // Coulomb coefficient ν (ν_cc or ν_cw)
  double alpha;      // exponent of δ in the damping term
  double core_overlap = 0.0;    // δ_c where the stiff core starts; 0: no core
  double core_stiffness = 0.0;  // k_c of the core
};

// δ^α with the two literature exponents special-cased: sqrt and identity are exact and cheaper
// than pow, and give the same bits as pow for those exponents.
inline double overlap_power(double delta, double alpha) {
  if (alpha == 0.5) return std::sqrt(delta);
  if (alpha == 1.0) return delta;
  return std::pow(delta, alpha);
}

// The elastic force k_n δ^{3/2}, plus k_c (δ − δ_c)^{3/2} beyond the core's overlap δ_c
// (MODEL.md §3): a soft shell over a stiff core, so soft rods cannot pass through each other.
inline double elastic_force(const ContactLaw& law, double delta) {
  const double shell = law.k_n * delta * std::sqrt(delta);
  if (!(law.core_overlap > 0.0) || !(delta > law.core_overlap)) return shell;
  const double into_core = delta - law.core_overlap;
  return shell + law.core_stiffness * into_core * std::sqrt(into_core);
}

// F_n = max(0, F_el(δ) − γ_n m_eff δ^α v_n)   (v_n < 0 when approaching).
inline double normal_force(const ContactLaw& law, double delta, double v_n, double m_eff) {
  const double elastic = elastic_force(law, delta);
  const double damping = law.gamma_n * m_eff * overlap_power(delta, law.alpha) * v_n;
  return std::max(0.0, elastic - damping);
}

// F_t = −min(γ_t m_eff δ^{1/2} |v_t|, ν F_n) · v_t/|v_t|: dynamic Coulomb friction, no history.
inline Vec2 tangential_force(const ContactLaw& law, double delta, Vec2 v_t, double m_eff,
                             double f_n) {
  const double speed2 = norm2(v_t);
  if (speed2 == 0.0) return {};
  const double cap = law.friction * f_n;
  // ν = 0 (the default) or F_n = 0: the cap is +0 and the magnitude min(viscous ≥ 0, +0) is +0,
  // so the law gives (−0/|v_t|) v_t = (−0) v_t — returned without the square root and the
  // division, which cost a quarter of a contact; the same bits, NaN in v_t included.
  if (cap == 0.0) return (-0.0) * v_t;
  const double speed = std::sqrt(speed2);
  const double viscous = law.gamma_t * m_eff * std::sqrt(delta) * speed;
  const double magnitude = std::min(viscous, cap);
  return (-magnitude / speed) * v_t;
}

// What a body contributes to a contact: its pose, the velocities used for the velocity-dependent
// forces (predicted, MODEL.md §6), its growth rate and mass. Hot data: 10 doubles.
struct ContactBody {
  double x, z;          // centre
  double ux, uz;        // unit axis
  double h;             // segment half-length
  double vx, vz;        // predicted centre velocity
  double omega;         // predicted angular velocity
  double growth_rate;   // a_g, or 0 when growth velocity is switched off in contacts
  double mass;
};
static_assert(sizeof(ContactBody) == 10 * sizeof(double), "hot contact data stays packed");

inline Segment segment_of(const ContactBody& b) { return {{b.x, b.z}, {b.ux, b.uz}, b.h}; }

// Velocity of the material point at axial coordinate s, evaluated at point c:
// V(c) = v + ω×(c − r) + a_g s u   (MODEL.md §3).
inline Vec2 material_velocity(const ContactBody& b, Vec2 c, double s) {
  const Vec2 arm{c.x - b.x, c.z - b.z};
  return Vec2{b.vx, b.vz} + cross(b.omega, arm) + (b.growth_rate * s) * Vec2{b.ux, b.uz};
}

struct RodContact {
  bool touching = false;
  bool crossing = false;   // axes intersect (Dist ≈ 0): pathological, counted
  double overlap = 0.0;    // δ
  Vec2 point;              // contact point c
  Vec2 force;              // force on body i; body j feels −force
};

// Below this axis distance the normal is undefined: the axes cross. [d]
inline constexpr double kCrossingDistance = 1e-9;

// Rod–rod contact of MODEL.md §3 between bodies i and j (diameter d = 1) whose axes have the
// closest points cp (closest_points(segment_of(bi), segment_of(bj))). Called with i the body of
// lower row index, so both rods of the pair get the same bits with opposite signs.
inline RodContact contact_at(const ContactBody& bi, const ContactBody& bj, const ClosestPoints& cp,
                             const ContactLaw& law) {
  RodContact out;
  constexpr double d = 1.0;
  if (!(cp.distance2 < d * d)) return out;
  const double dist = std::sqrt(cp.distance2);
  out.touching = true;
  out.overlap = d - dist;
  Vec2 n;
  if (dist > kCrossingDistance) {
    n = (1.0 / dist) * (cp.on_a - cp.on_b);
  } else {
    // Crossing axes: push along the perpendicular to u_j, towards r_i (MODEL.md §3).
    out.crossing = true;
    n = {-bj.uz, bj.ux};
    if (dot(n, Vec2{bi.x - bj.x, bi.z - bj.z}) < 0.0) n = -n;
  }
  out.point = 0.5 * (cp.on_a + cp.on_b);
  const Vec2 v_ij = material_velocity(bi, out.point, cp.s) - material_velocity(bj, out.point, cp.t);
  const double v_n = dot(v_ij, n);
  const Vec2 v_t = v_ij - v_n * n;
  const double m_eff = bi.mass * bj.mass / (bi.mass + bj.mass);
  const double f_n = normal_force(law, out.overlap, v_n, m_eff);
  out.force = f_n * n + tangential_force(law, out.overlap, v_t, m_eff, f_n);
  return out;
}

inline RodContact rod_contact(const ContactBody& bi, const ContactBody& bj, const ContactLaw& law) {
  return contact_at(bi, bj, closest_points(segment_of(bi), segment_of(bj)), law);
}

struct WallContact {
  bool touching = false;
  double overlap = 0.0;
  Vec2 point;   // contact point: midway through the overlap, on the line through the cap centre
  Vec2 force;   // force on the rod
};

// A cap centre E (axial coordinate s) against the side wall nearer to it (MODEL.md §4):
// δ = d/2 − (Lx/2 − |E_x|) (rods/overlap_depth.hpp), normal −sign(E_x) x̂, m_eff = m.
inline WallContact wall_contact(const ContactBody& b, double s, double half_width,
                                const ContactLaw& law) {
  WallContact out;
  const Vec2 e{b.x + s * b.ux, b.z + s * b.uz};
  const double delta = sphere_wall_overlap(e.x, half_width);
  if (!(delta > 0.0)) return out;
  out.touching = true;
  out.overlap = delta;
  const Vec2 n{e.x > 0.0 ? -1.0 : 1.0, 0.0};
  out.point = e - (0.5 - 0.5 * delta) * n;
  const Vec2 v = material_velocity(b, out.point, s);
  const double v_n = dot(v, n);
  const Vec2 v_t = v - v_n * n;
  const double f_n = normal_force(law, delta, v_n, b.mass);
  out.force = f_n * n + tangential_force(law, delta, v_t, b.mass, f_n);
  return out;
}

}  // namespace rods
