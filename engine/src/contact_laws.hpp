// The contact laws of one step (MODEL.md §3–4), built once per step from the parameters.
#pragma once

#include "rods/contact_law.hpp"
#include "rods/params.hpp"
#include "rods/sphere_chain.hpp"

namespace rods {

struct ContactLaws {
  ContactLaw rod;   // rod–rod, friction ν_cc
  ContactLaw wall;  // rod–wall, friction ν_cw
  ContactRule rod_rule = ContactRule::kClosestPoints;  // where rod–rod contacts sit (MODEL.md §3)
  double sphere_spacing = 0.0;  // sphere_chain: the largest gap between sphere centres [d]
};

// Overdamped, the normal damping is left out: with velocities F/(μ m) of the previous evaluation
// it would feed each contact force back with a gain 2γ_n δ^{1/2}/μ ≫ 1 and diverge; the
// substrate drag is the dissipation (MODEL.md §6).
//
// With contact_scales_with_growth the rates are per unit growth rate (values given for a = 1):
// stiffnesses × a², dampings × a (MODEL.md §3). At a = 1 the factors are exactly 1.
inline ContactLaws contact_laws(const Params& p) {
  const double s = p.contact_scales_with_growth ? p.a : 1.0;  // a in units of 1/time
  const double k_n = p.k_n * (s * s);
  const double k_c = p.contact_core_stiffness * (s * s);
  const double gamma_n = p.overdamped ? 0.0 : p.gamma_n * s;
  const double gamma_t = p.gamma_t * s;
  return {{k_n, gamma_n, gamma_t, p.nu_cc, p.alpha, p.contact_core_overlap, k_c},
          {k_n, gamma_n, gamma_t, p.nu_cw, p.alpha, p.contact_core_overlap, k_c},
          p.contact_rule,
          p.contact_sphere_spacing};
}

// The rod–rod contact of bodies i < j under the step's rule, from the closest points of their
// axes, with the first moment of its forces about its point (zero for closest_points).
inline ChainContact rod_contact_by_rule(const ContactBody& bi, const ContactBody& bj,
                                        const ClosestPoints& cp, const ContactLaws& laws) {
  if (laws.rod_rule == ContactRule::kSphereChain) {
    return sphere_chain_contact(bi, bj, cp, laws.rod, laws.sphere_spacing);
  }
  return {contact_at(bi, bj, cp, laws.rod), {}};
}

}  // namespace rods
