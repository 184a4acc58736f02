// Timed parameter changes of a batch run (`--set T:name=value`), e.g. a μ step inside a run.
//
// A change is due at the first step boundary with time + dt/2 ≥ T, i.e. the boundary nearest T,
// and is applied there before anything else happens at that boundary (a checkpoint taken there
// includes it). The schedule and how many of its changes are applied travel in the checkpoint
// (extension "batch.schedule"), so a restarted run applies exactly the ones still pending.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "rods/params.hpp"
#include "rods/world.hpp"

namespace rods::server {

struct ScheduledChange {
  double time = 0.0;        // [time]
  std::string name;         // a parameter of rods::param_specs()
  ParamValue value;
  std::string text;         // as given: "T:name=value"
};

struct Schedule {
  std::vector<ScheduledChange> changes;  // by time; equal times in the order given
  std::size_t applied = 0;               // changes[0, applied) are in force

  bool same_changes(const Schedule& other) const;
};

inline constexpr const char* kScheduleExtension = "batch.schedule";

// Parses "T:name=value". Throws std::invalid_argument with a message naming the text when it is
// malformed (a usage error), ParamError when the name is not a parameter (a config error).
ScheduledChange parse_change(std::string_view text);
// Parses the texts and orders the changes by time (stably).
Schedule make_schedule(const std::vector<std::string>& texts);

// Applies the pending changes in order to a copy of `params`, checking each name, value, the
// live flag and the validated result. Throws ParamError naming the change.
void check_schedule(const Schedule& schedule, const Params& params);

// Applies every pending change due at this step boundary, logging each. Throws ParamError.
void apply_due_changes(World& world, Schedule& schedule);

std::string encode_schedule(const Schedule& schedule);
// Throws std::invalid_argument when the text is damaged.
Schedule decode_schedule(std::string_view text);

}  // namespace rods::server
