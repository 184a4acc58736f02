#include "growth_arrest.hpp"

#include <algorithm>
#include <cmath>

#include "rods/contact_geometry.hpp"

namespace rods {

std::vector<double> deepest_overlaps(const Params& params, const std::vector<ContactBody>& bodies,
                                     const NeighbourList& neighbours) {
  const std::size_t n = bodies.size();
  const double half_width = 0.5 * params.Lx;
  std::vector<double> deepest(n, 0.0);
  // Each rod scans all its partners (every pair twice): a rod's maximum depends on nothing
  // another thread writes, so the result is the same for any thread count.
#pragma omp parallel for schedule(static) num_threads(static_cast<int>(params.threads))
  for (std::size_t i = 0; i < n; ++i) {
    const ContactBody& bi = bodies[i];
    const Segment si = segment_of(bi);
    double most = 0.0;
    const std::int32_t* partners = neighbours.partners(i);
    for (std::int32_t k = 0; k < neighbours.partner_count(i); ++k) {
      const ContactBody& bj = bodies[static_cast<std::size_t>(partners[k])];
      const ClosestPoints cp = closest_points(si, segment_of(bj));
      if (cp.distance2 < 1.0) most = std::max(most, 1.0 - std::sqrt(cp.distance2));
    }
    most = std::max({most, wall_overlap(bi, bi.h, half_width), wall_overlap(bi, -bi.h, half_width)});
    deepest[i] = most;
  }
  return deepest;
}

void arrest_growth(const Params& params, const RodStore& rods, const NeighbourList& neighbours,
                   std::vector<ContactBody>& scratch, GrowthFactors& growth) {
  const double arrest_at = params.growth_arrest_overlap;
  if (!(arrest_at > 0.0)) {
    if (!growth.arrest.empty()) {
      growth.arrest.clear();
      growth.dt = -1.0;
      growth.refresh(rods, params.dt);
    }
    return;
  }
  fill_bodies_at_rest(params, rods, scratch);
  const std::vector<double> deepest = deepest_overlaps(params, scratch, neighbours);
  const std::size_t n = rods.size();
  growth.arrest.resize(n);
  growth.factor.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double g = std::max(0.0, 1.0 - deepest[i] / arrest_at);
    growth.arrest[i] = g;
    growth.factor[i] = std::exp(rods.growth_rate[i] * g * params.dt);
  }
  growth.dt = -1.0;  // these factors hold for this step only: recompute at the next
}

}  // namespace rods
