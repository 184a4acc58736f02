// The sphere_chain rod–rod contact of MODEL.md §3 (switch `contact_rule`; issue 10, hypothesis 4;
// the virtual-sphere algorithm of Volfson, Kudrolli & Tsimring, PRE 70, 051312 (2004)): each
// rod's axis carries a line of virtual sphere centres, and every sphere is a contact against the
// other rod's axis segment, taken both ways with weight 1/2. A segment is smooth, so the force
// has no corrugation; a side-by-side pair feels a force spread along its overlap and a torque
// against relative rotation, where closest_points puts one central force at the midpoint.
#pragma once

#include <cstdint>

#include "rods/contact_geometry.hpp"
#include "rods/contact_law.hpp"

namespace rods {

// The first moment of a contact's sub-contact forces F_k (on rod i, at points c_k) about its
// reference point p = RodContact::point: M_αβ = Σ_k (c_k − p)_α F_k,β. With the total force F
// it gives rod i's torque (p − r_i)×F + M_xz − M_zx and virial (p − r_i)⊗F + M exactly, and rod
// j's (p − r_j)×(−F) − (M_xz − M_zx) and (p − r_j)⊗(−F) − M. Zero for a single contact point.
struct ContactMoment {
  double xx = 0.0, xz = 0.0, zx = 0.0, zz = 0.0;  // [force·d]
};

struct ChainContact {
  RodContact contact;     // deepest sub-contact overlap, p, total force on i; crossing: the axes cross
  ContactMoment moment;   // about contact.point
};

// Virtual spheres on an axis of half-length h at spacing at most `spacing`:
// n = max(1, ceil(2h/spacing) + 1), from one cap centre to the other (a disk, h = 0, has one).
std::int64_t chain_sphere_count(double h, double spacing);

// Axial coordinate of sphere k of n on an axis of half-length h: h (2k/(n − 1) − 1), exactly
// −h and h at the two ends (so an end sphere is bit for bit the clamped closest point), 0 for n = 1.
double chain_sphere_position(std::int64_t k, std::int64_t n, double h);

// The sphere_chain contact between bodies i and j (i the lower row index, as for contact_at), given the
// closest points cp of their axes: the pair touches only if cp.distance2 < d² (no sphere on an
// axis comes nearer the other axis than the axes do), and cp's midpoint is the reference point p.
// Each sub-contact is contact_at (rods/contact_law.hpp) with the sphere centre as one closest
// point and the nearest point of the other axis as the other: the same law, material velocities
// at the sub-contact point, m_eff of the two rods.
ChainContact sphere_chain_contact(const ContactBody& bi, const ContactBody& bj,
                                  const ClosestPoints& cp, const ContactLaw& law, double spacing);

inline ChainContact sphere_chain_contact(const ContactBody& bi, const ContactBody& bj,
                                         const ContactLaw& law, double spacing) {
  return sphere_chain_contact(bi, bj, closest_points(segment_of(bi), segment_of(bj)), law, spacing);
}

}  // namespace rods
