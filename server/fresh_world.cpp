#include "fresh_world.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rods::server {
namespace {

// How many rods the initial band could hold at most: N0 disjoint capsules of length >= ell0,
// centres in |x| < Lx/2 - ell0, |z| < Lz/4 (MODEL.md §7), each within its longest half-extent
// of its centre. Only a fresh run places rods, so this is checked here and not in validate(),
// where a live change of ell0 would be refused for an N0 that mattered at t = 0 only.
double initial_capacity(const Params& p) {
  const double cylinder_min = p.length_includes_caps ? p.ell0 - 1.0 : p.ell0;
  const double half_extent_max = p.length_includes_caps ? p.ell0 : p.ell0 + 0.5;
  const double reach_area = (p.Lx - 2.0 * p.ell0 + 2.0 * half_extent_max) * (0.5 * p.Lz + 2.0 * half_extent_max);
  return std::floor(reach_area / (cylinder_min + 0.25 * std::numbers::pi));
}

}  // namespace

World fresh_world(const Params& params) {
  const double capacity = initial_capacity(params);
  if (static_cast<double>(params.N0) > capacity) {
    throw ParamError("N0", format_param_value(params.N0), "<= " + format_param_value(capacity),
                     "parameter 'N0' = " + format_param_value(params.N0) + " rods cannot fit in the initial band of a " +
                         format_param_value(params.Lx) + " x " + format_param_value(params.Lz) +
                         " channel with ell0 = " + format_param_value(params.ell0) + ": at most " +
                         format_param_value(capacity) + " could (decrease N0 or ell0, or enlarge the channel)");
  }
  try {
    return World(params);
  } catch (const ParamError&) {
    throw;
  } catch (const std::runtime_error& err) {
    // Random placement gives up well before the capacity (MODEL.md §7): still the config's doing.
    throw ParamError("N0", format_param_value(params.N0), "fewer rods", "parameter 'N0' = " +
                         format_param_value(params.N0) + ": " + err.what());
  }
}

}  // namespace rods::server
