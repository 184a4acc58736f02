#include "cycle.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "rods/proto/limits.hpp"

namespace rods::client {
namespace {

double round12(double x) {
  char text[64];
  std::snprintf(text, sizeof text, "%.12g", x);
  return std::strtod(text, nullptr);
}

}  // namespace

CyclePlan make_cycle(const std::string& name, double from, double to, double step, double hold,
                     double start) {
  for (double v : {from, to, step, hold, start}) {
    if (!std::isfinite(v)) throw std::invalid_argument("cycle: every number must be finite");
  }
  if (!(step > 0)) throw std::invalid_argument("--step must be > 0 (the size of each stage's change)");
  if (!(hold > 0)) throw std::invalid_argument("--hold must be > 0 (simulated time per stage)");
  if (to == from) throw std::invalid_argument("--to must differ from --from");
  const double span = std::fabs(to - from);
  const double steps = span / step;
  const long n = std::lround(steps);
  if (n < 1 || std::fabs(steps - static_cast<double>(n)) > 1e-6 * std::max(1.0, steps)) {
    throw std::invalid_argument("--to - --from must be a whole number of --step; got (" +
                                std::to_string(to) + " - " + std::to_string(from) + ") / " +
                                std::to_string(step) + " = " + std::to_string(steps));
  }
  if (static_cast<std::size_t>(2 * n + 1) > proto::kMaxScheduleItems) {
    throw std::invalid_argument("a cycle of " + std::to_string(2 * n + 1) + " stages is longer than one schedule add takes (" +
                                std::to_string(proto::kMaxScheduleItems) + " items); use a larger --step");
  }
  CyclePlan plan;
  plan.name = name;
  plan.start = start;
  plan.hold = hold;
  const double sign = to > from ? 1.0 : -1.0;
  std::vector<double> values;
  for (long k = 0; k <= n; ++k) values.push_back(round12(from + sign * static_cast<double>(k) * step));
  values.back() = to;
  for (long k = n - 1; k >= 0; --k) values.push_back(values[static_cast<std::size_t>(k)]);
  for (std::size_t k = 0; k < values.size(); ++k) {
    plan.stages.push_back({values[k], round12(start + static_cast<double>(k) * hold)});
  }
  return plan;
}

proto::Json CyclePlan::schedule_params() const {
  proto::Json items = proto::Json::array();
  for (const CycleStage& s : stages) items.push_back({{"name", name}, {"value", s.value}, {"at_time", s.at_time}});
  return {{"action", "add"}, {"items", items}};
}

int CyclePlan::stage_at(double t, double dt) const {
  int k = -1;
  for (std::size_t i = 0; i < stages.size(); ++i) {
    if (t + 0.5 * dt >= stages[i].at_time) k = static_cast<int>(i);
  }
  return k;
}

}  // namespace rods::client
