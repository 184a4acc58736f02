// A hysteresis cycle as one exact schedule: the parameter steps from `from` to `to` in steps of
// `step` and back (the top value once), each stage held `hold` time units:
//
//   value_k = from, from + step, ..., to, to - step, ..., from     (2n + 1 stages, n = (to-from)/step)
//   stage k starts at start + k * hold; the cycle ends at start + (2n + 1) * hold.
//
// 0.1 -> 0.8 by 0.05 is 29 stages. Values are rounded to 12 significant digits, so stage 5 of
// that cycle is 0.35, not 0.35000000000000003.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "rods/proto/json.hpp"

namespace rods::client {

struct CycleStage {
  double value = 0.0;
  double at_time = 0.0;
};

struct CyclePlan {
  std::string name;                 // the parameter, e.g. "mu"
  std::vector<CycleStage> stages;
  double start = 0.0, hold = 0.0;
  double end() const { return start + static_cast<double>(stages.size()) * hold; }
  // The `schedule add` params: {"action": "add", "items": [{name, value, at_time}, ...]}.
  proto::Json schedule_params() const;
  // Which stage is in force at time t (-1 before the first), with half a step of tolerance.
  int stage_at(double t, double dt) const;
};

// Throws std::invalid_argument naming the option when the cycle makes no sense (step <= 0,
// to == from, (to - from) not a whole number of steps, hold <= 0).
CyclePlan make_cycle(const std::string& name, double from, double to, double step, double hold,
                     double start);

}  // namespace rods::client
