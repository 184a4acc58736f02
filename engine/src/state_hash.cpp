// The canonical state hash and the invariants of a state.
#include <xxhash.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <unordered_set>

#include "rods/world_state.hpp"

namespace rods {

std::uint64_t state_hash(const WorldState& state) {
  XXH3_state_t* h = XXH3_createState();
  XXH3_64bits_reset(h);
  // Column by column over the store in its row order, which is state too (rods/spatial_order.hpp):
  // the bytes are the state, in a fixed order.
  state.rods.for_each_column([h](const auto& column) {
    if (!column.empty()) XXH3_64bits_update(h, column.data(), column.size() * sizeof(column[0]));
  });
  const std::int64_t counters[] = {static_cast<std::int64_t>(state.rods.size()),
                                   state.step, state.time_origin_step, state.next_id,
                                   state.exits_low, state.exits_high, state.divisions,
                                   state.crossing_contacts, state.next_sample_index};
  XXH3_64bits_update(h, counters, sizeof(counters));
  const double reals[] = {state.time, state.time_origin, state.sample_origin};
  XXH3_64bits_update(h, reals, sizeof(reals));
  const std::uint64_t out = XXH3_64bits_digest(h);
  XXH3_freeState(h);
  return out;
}

std::string hash_hex(std::uint64_t hash) {
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

std::string check_state(const WorldState& s, double Lx) {
  const RodStore& r = s.rods;
  const std::size_t n = r.size();
  std::string bad;
  r.for_each_column([&](const auto& column) {
    if (column.size() != n && bad.empty()) bad = "rod columns have different lengths";
  });
  if (!bad.empty()) return bad;
  auto rod = [&](std::size_t i) { return "rod id " + std::to_string(r.id[i]); };
  // Unique ids, in any row order (the store is in spatial order, rods/spatial_order.hpp).
  std::unordered_set<std::int64_t> ids;
  ids.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double values[] = {r.x[i], r.z[i], r.theta[i], r.vx[i], r.vz[i], r.omega[i],
                             r.length[i], r.growth_rate[i], r.division_length[i],
                             r.birth_time[i], r.fx[i], r.fz[i], r.torque[i]};
    for (double v : values) {
      if (!std::isfinite(v)) return rod(i) + " has a non-finite value";
    }
    if (r.id[i] < 0) return rod(i) + ": ids must be non-negative";
    if (!ids.insert(r.id[i]).second) return rod(i) + ": ids must be unique (this id is on two rods)";
    if (r.id[i] >= s.next_id) return rod(i) + ": id not below next_id " + std::to_string(s.next_id);
    if (!(r.length[i] > 0.0)) return rod(i) + ": length must be positive";
    if (!(r.growth_rate[i] >= 0.0)) return rod(i) + ": growth rate must be non-negative";
    if (!(r.division_length[i] > 0.0)) return rod(i) + ": division length must be positive";
    if (std::fabs(r.x[i]) > 0.5 * Lx + 1.0) return rod(i) + ": centre outside the side walls";
  }
  if (s.step < 0 || s.time_origin_step > s.step) return "step counters are inconsistent";
  if (!std::isfinite(s.time) || !std::isfinite(s.time_origin) || !std::isfinite(s.sample_origin))
    return "time is not finite";
  if (s.exits_low < 0 || s.exits_high < 0 || s.divisions < 0 || s.next_sample_index < 0 ||
      s.crossing_contacts < 0)
    return "negative counters";
  return "";
}

}  // namespace rods
