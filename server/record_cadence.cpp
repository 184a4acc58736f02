#include "record_cadence.hpp"

#include <array>

namespace rods::server {

std::optional<std::string> record_cadence_violation(const Params& next, std::string_view name) {
  if (name != "dt" && name != "sample_interval" && name != "snapshot_interval" && name != "field_interval") {
    return std::nullopt;
  }
  struct Floor {
    const char* interval;
    double value;
    double steps;
    bool zero_allowed;
  };
  const std::array<Floor, 3> floors = {{
      {"sample_interval", next.sample_interval, kMinSampleSteps, false},
      {"snapshot_interval", next.snapshot_interval, kMinRecordSteps, true},
      {"field_interval", next.field_interval, kMinRecordSteps, true},
  }};
  for (const Floor& f : floors) {
    const double floor = f.steps * next.dt;
    if ((f.zero_allowed && f.value == 0.0) || f.value >= floor) continue;
    return std::string(f.interval) + " = " + format_param_value(f.value) + " would record more often than a client may ask: " +
           "over the protocol it must be >= " + format_param_value(f.steps) + " dt = " + format_param_value(floor) +
           (f.zero_allowed ? " (or 0: off)" : "") + " at dt = " + format_param_value(next.dt) +
           (name == "dt" ? "; raise " + std::string(f.interval) + " first" : "") +
           "; finer recording is set in the config of a new run";
  }
  return std::nullopt;
}

}  // namespace rods::server
