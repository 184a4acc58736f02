// The batch progress line's ETA (issue 14 item 27). Time per step is proportional to the rod
// count, so the time left is the rods there are now times the steps left, at the rod-step rate
// of the last report interval. The average since the start counted the filling channel's few
// rods as if they stayed few (11 s predicted, 25 s taken); while the channel still fills this
// estimate is low too, but only by the growth still to come.
#pragma once

#include <cstddef>

namespace rods::server {

// Wall seconds from `time` to `until`; -1 while no rate is known.
inline double eta_seconds(double time, double until, double dt, std::size_t rods, double rod_steps_per_s) {
  if (!(rod_steps_per_s > 0) || !(dt > 0)) return -1.0;
  const double steps_left = until > time ? (until - time) / dt : 0.0;
  return static_cast<double>(rods) * steps_left / rod_steps_per_s;
}

}  // namespace rods::server
