// Whether a step with two or more threads always runs on the worker team, or on whichever of
// the team and the calling thread alone was measured faster (engine/src/team_choice.hpp). Not a
// parameter of the model: both give the same bits, so, like the SIMD level (rods/simd.hpp), it
// is a process-wide setting outside Params, checkpoints and state hashes. Chosen by the
// environment variable RODS_TEAM (auto | always, default auto) or set_team_use (rods-bench
// --team, the tests: the suite runs with RODS_TEAM=always so that every multi-thread test
// exercises the team on every step, as before the measured choice).
#pragma once

#include <string>
#include <string_view>

namespace rods {

enum class TeamUse { kMeasured, kAlways };

// "auto" (measured) or "always". Throws std::invalid_argument naming the value and the allowed ones.
TeamUse resolve_team_use(std::string_view choice);
// The setting in use: RODS_TEAM resolved at first use, unless set_team_use chose another.
TeamUse team_use();
void set_team_use(TeamUse use);
std::string team_use_name(TeamUse use);  // "auto", "always"

}  // namespace rods
