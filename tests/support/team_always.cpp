// Linked into every test binary (tests/CMakeLists.txt, rods_add_gtest): its worlds with two or
// more threads run every step on the worker team (RODS_TEAM=always, rods/team_use.hpp), as
// before the engine measured whether the team pays, so each multi-thread test exercises the
// team on every step; rodd processes the tests start inherit it. A test of the measured choice
// sets it itself. An RODS_TEAM already set in the environment is left as it is.
#include <cstdlib>

namespace {
const int kTeamAlways = (setenv("RODS_TEAM", "always", 0), 0);
}  // namespace
