#include "step_failure.hpp"

#include <cmath>
#include <sstream>

#include "contact_laws.hpp"

namespace rods {

std::string describe_step_failure(const Params& params, const RodStore& r,
                                  const std::vector<ContactBody>& bodies,
                                  const NeighbourList& neighbours, std::int64_t step,
                                  bool non_finite, double max_overlap) {
  std::ostringstream msg;
  msg << "step " << step << ": ";
  if (non_finite) {
    msg << "non-finite position or velocity for rod id(s)";
    int listed = 0;
    for (std::size_t i = 0; i < r.size() && listed < 8; ++i) {
      if (!std::isfinite(r.vx[i] + r.vz[i] + r.omega[i] + r.x[i] + r.z[i] + r.theta[i])) {
        msg << " " << r.id[i];
        ++listed;
      }
    }
    return msg.str();
  }
  msg << "overlap " << max_overlap << " d exceeds max_overlap = " << params.max_overlap
      << " between";
  const ContactLaws laws = contact_laws(params);
  int listed = 0;
  for (std::size_t i = 0; i < r.size() && listed < 4; ++i) {
    for (std::int32_t k = 0; k < neighbours.partner_count(i); ++k) {
      const auto j = static_cast<std::size_t>(neighbours.partners(i)[k]);
      if (j <= i) continue;
      const RodContact c =
          rod_contact_by_rule(bodies[i], bodies[j],
                              closest_points(segment_of(bodies[i]), segment_of(bodies[j])), laws)
              .contact;
      if (c.touching && c.overlap > params.max_overlap) {
        msg << " rods " << r.id[i] << " and " << r.id[j] << " (delta " << c.overlap << ")";
        ++listed;
      }
    }
    for (double s : {bodies[i].h, -bodies[i].h}) {
      const WallContact w = wall_contact(bodies[i], s, 0.5 * params.Lx, laws.wall);
      if (w.touching && w.overlap > params.max_overlap) {
        msg << " rod " << r.id[i] << " and a side wall (delta " << w.overlap << ")";
        ++listed;
      }
    }
  }
  msg << "; the time step is too large for these forces (decrease dt) or k_n too small";
  return msg.str();
}

}  // namespace rods
