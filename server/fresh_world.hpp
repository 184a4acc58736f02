// The World of a fresh run, for batch and daemon alike.
#pragma once

#include "rods/params.hpp"
#include "rods/world.hpp"

namespace rods::server {

// The initial colony of `params` (validated). When its N0 rods cannot be placed in the initial
// band, that is the config's fault, not an internal error: throws ParamError naming N0.
World fresh_world(const Params& params);

}  // namespace rods::server
