#include "schedule.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "decimal_number.hpp"

namespace rods::server {
namespace {

ParamValue parse_value(const std::string& text) {
  if (text == "true") return true;
  if (text == "false") return false;
  if (const auto i = cli::parse_decimal_integer(text)) return *i;
  if (const auto d = cli::parse_decimal(text)) return *d;
  return text;  // an enum choice, e.g. mass_model=volume (a wrong type is refused by the table)
}

}  // namespace

bool Schedule::same_changes(const Schedule& other) const {
  if (changes.size() != other.changes.size()) return false;
  for (std::size_t k = 0; k < changes.size(); ++k) {
    const ScheduledChange& a = changes[k];
    const ScheduledChange& b = other.changes[k];
    if (a.time != b.time || a.name != b.name || a.value != b.value) return false;
  }
  return true;
}

ScheduledChange parse_change(std::string_view text) {
  const std::string s(text);
  const auto colon = s.find(':');
  const auto eq = s.find('=', colon == std::string::npos ? 0 : colon);
  auto bad = [&](const std::string& why) {
    return std::invalid_argument("--set '" + s + "': " + why +
                                 " (expected TIME:NAME=VALUE, e.g. 12.5:mu=0.3)");
  };
  if (colon == std::string::npos || eq == std::string::npos) throw bad("missing ':' or '='");
  ScheduledChange c;
  const std::string time_text = s.substr(0, colon);
  const auto time = cli::parse_decimal(time_text);
  c.time = time.value_or(-1.0);
  if (!time || c.time < 0) {
    throw bad("time '" + time_text + "' is not a non-negative number");
  }
  c.name = s.substr(colon + 1, eq - colon - 1);
  if (find_param_spec(c.name) == nullptr) {
    try {
      get_param(Params{}, c.name);  // the table's message: the nearest name and all known ones
    } catch (const ParamError& err) {
      throw ParamError(err.key(), err.value(), err.allowed(), "--set '" + s + "': " + err.what());
    }
  }
  c.value = parse_value(s.substr(eq + 1));
  c.text = s;
  return c;
}

Schedule make_schedule(const std::vector<std::string>& texts) {
  Schedule schedule;
  for (const std::string& t : texts) schedule.changes.push_back(parse_change(t));
  std::stable_sort(schedule.changes.begin(), schedule.changes.end(),
                   [](const ScheduledChange& a, const ScheduledChange& b) { return a.time < b.time; });
  return schedule;
}

void check_schedule(const Schedule& schedule, const Params& params) {
  Params p = params;
  for (std::size_t k = schedule.applied; k < schedule.changes.size(); ++k) {
    const ScheduledChange& c = schedule.changes[k];
    const ParamSpec* spec = find_param_spec(c.name);
    if (spec != nullptr && !spec->live) {
      throw ParamError(c.name, format_param_value(c.value), "not settable at run time",
                       "--set '" + c.text + "': parameter '" + c.name +
                           "' cannot change while the colony runs");
    }
    try {
      set_param(p, c.name, c.value);
      validate(p);
    } catch (const ParamError& err) {
      throw ParamError(err.key(), err.value(), err.allowed(), "--set '" + c.text + "': " + err.what());
    }
  }
}

void apply_due_changes(World& world, Schedule& schedule) {
  while (schedule.applied < schedule.changes.size()) {
    const ScheduledChange& c = schedule.changes[schedule.applied];
    const WorldState& s = world.state();
    if (s.time + 0.5 * world.params().dt < c.time) return;
    Params next = world.params();
    const std::string before = format_param_value(get_param(next, c.name));
    set_param(next, c.name, c.value);
    world.set_params(next);
    spdlog::info("step {} t={:.6g}: {} = {} (was {}), scheduled for t={}", s.step, s.time, c.name,
                 format_param_value(get_param(world.params(), c.name)), before, c.time);
    schedule.applied += 1;
  }
}

std::string encode_schedule(const Schedule& schedule) {
  std::string out = "applied=" + std::to_string(schedule.applied) + "\n";
  for (const ScheduledChange& c : schedule.changes) out += c.text + "\n";
  return out;
}

Schedule decode_schedule(std::string_view text) {
  std::istringstream in{std::string(text)};
  std::string line;
  if (!std::getline(in, line) || !line.starts_with("applied=")) {
    throw std::invalid_argument("schedule extension lacks its 'applied=' line");
  }
  std::vector<std::string> texts;
  std::string change;
  while (std::getline(in, change)) {
    if (!change.empty()) texts.push_back(change);
  }
  Schedule schedule = make_schedule(texts);
  char* end = nullptr;
  const unsigned long long applied = std::strtoull(line.c_str() + 8, &end, 10);
  if (*end != '\0' || applied > schedule.changes.size()) {
    throw std::invalid_argument("schedule extension has a bad count: '" + line + "'");
  }
  schedule.applied = static_cast<std::size_t>(applied);
  return schedule;
}

}  // namespace rods::server
