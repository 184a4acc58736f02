#include "rods/time_step_advice.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "contact_laws.hpp"

namespace rods {
namespace {

// The defaults' resolution (MODEL.md §6): dt = 2×10⁻⁴ gives ≥ 40 steps per contact at
// k_n = 2×10⁶ and a = 1.
constexpr double kReferenceSteps = 40;
constexpr double kReferenceContactTime = kReferenceSteps * 2e-4;  // [time]
constexpr double kReferenceStiffness = 2e6;           // [mass/(d^0.5 time²)]

}  // namespace

double steps_per_contact(const Params& p) {
  if (p.overdamped) return std::numeric_limits<double>::infinity();
  // The stiffnesses as the step applies them (× a² under contact_scales_with_growth).
  const ContactLaw law = contact_laws(p).rod;
  const double stiffness = std::max(law.k_n, law.core_overlap > 0.0 ? law.core_stiffness : 0.0);
  const double contact_time = kReferenceContactTime *
                              std::pow(kReferenceStiffness / stiffness, 0.4) *
                              std::pow(1.0 / p.a, 0.2);  // speeds ∝ a (validated > 0)
  return contact_time / p.dt;
}

std::string time_step_advice(const Params& p) {
  const double steps = steps_per_contact(p);
  if (!(steps < kAdvisedStepsPerContact)) return {};
  const double advised = p.dt * steps / kReferenceSteps;  // the defaults' resolution
  std::ostringstream msg;
  msg << "dt = " << p.dt << " resolves a rod contact in about " << std::lround(steps)
      << " steps (estimated for k_n = " << p.k_n;
  if (p.contact_core_overlap > 0.0) msg << ", core k_c = " << p.contact_core_stiffness;
  msg << ", a = " << p.a;
  if (p.contact_scales_with_growth) msg << ", contact law x a^2 (contact_scales_with_growth)";
  msg << "; the defaults take >= 40, where results are checked converged): the run may stop at "
         "the overlap bound; take dt <= "
      << std::setprecision(3) << advised << " (the contact time scales as k^(-2/5)"
      << (p.contact_scales_with_growth ? " and as 1/a)" : " and as a^(-1/5))");
  return msg.str();
}

}  // namespace rods
