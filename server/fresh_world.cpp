#include "fresh_world.hpp"

#include <stdexcept>

namespace rods::server {

World fresh_world(const Params& params) {
  try {
    return World(params);
  } catch (const ParamError&) {
    throw;
  } catch (const std::runtime_error& err) {
    // The only way a validated Params fails here: random placement found no room (MODEL.md §7).
    throw ParamError("N0", format_param_value(params.N0), "fewer rods", "parameter 'N0' = " +
                         format_param_value(params.N0) + ": " + err.what());
  }
}

}  // namespace rods::server
