// The World of a fresh run, for batch and daemon alike.
#pragma once

#include "rods/params.hpp"
#include "rods/world.hpp"

namespace rods::server {

// The initial colony of `params` (validated). When its N0 rods cannot fit in the initial band
// (more than its area holds, or random placement finds no room), that is the config's fault,
// not an internal error: throws ParamError naming N0.
World fresh_world(const Params& params);

}  // namespace rods::server
