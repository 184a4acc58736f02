// The mutable state of a colony: everything a checkpoint holds and the state hash covers.
// Nothing here can be rebuilt from the rest (neighbour lists, hot copies and caches live in
// the World and are rebuilt identically on load).
#pragma once

#include <cstdint>
#include <string>

#include "rods/rod_store.hpp"

namespace rods {

struct WorldState {
  RodStore rods;                       // in the row order of rods/spatial_order.hpp

  std::int64_t step = 0;               // steps taken since t = 0
  double time = 0.0;                   // simulation time [time]
  // time = time_origin + (step − time_origin_step)·dt, so that 10⁹ steps do not accumulate
  // round-off; the origin moves when dt changes.
  std::int64_t time_origin_step = 0;
  double time_origin = 0.0;

  std::int64_t next_id = 0;            // the id the next new rod takes
  std::int64_t exits_low = 0;          // rods that left through z = −Lz/2
  std::int64_t exits_high = 0;         // rods that left through z = +Lz/2
  std::int64_t divisions = 0;          // divisions since t = 0
  std::int64_t crossing_contacts = 0;  // pathological contacts with crossing axes (rod-steps)

  // Observables are sampled at t = sample_origin + k·sample_interval; k = next_sample_index.
  double sample_origin = 0.0;
  std::int64_t next_sample_index = 0;

  // The time of step boundary k: the single formula every caller uses.
  double time_at(std::int64_t k, double dt) const {
    return time_origin + static_cast<double>(k - time_origin_step) * dt;
  }

  double next_sample_time(double sample_interval) const {
    return sample_origin + static_cast<double>(next_sample_index) * sample_interval;
  }
};

// XXH3-64 over the state as stored (rods in row order, then counters), as 16 hex digits.
std::uint64_t state_hash(const WorldState& state);
std::string hash_hex(std::uint64_t hash);

// Checks the invariants a loaded or constructed state must satisfy (finite values, ids unique
// and ascending, positive lengths and growth rates, consistent counters). Returns an empty
// string when the state is sound, else what is wrong, naming the rod.
std::string check_state(const WorldState& state, double Lx);

}  // namespace rods
