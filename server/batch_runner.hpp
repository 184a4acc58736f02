// Batch mode of rodd: run the colony to a simulation time, with progress lines, then print the
// state hash. The daemon's simulation thread drives the World the same way.
#pragma once

#include <ostream>

#include "rods/world.hpp"

namespace rods::server {

struct BatchOptions {
  double until = 0.0;               // simulation time to reach [time]
  double progress_every_s = 5.0;    // wall-clock seconds between progress lines
};

// Returns a sysexits-style code: 0 when the time was reached, 70 when the simulation stopped on
// an error (the message is logged).
int run_batch(World& world, const BatchOptions& options, std::ostream& result_out);

}  // namespace rods::server
