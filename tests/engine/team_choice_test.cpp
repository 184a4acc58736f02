// The measured choice between the worker team and one thread (engine/src/team_choice.hpp): a
// probe of alternating team and one-thread blocks, the first steps of each block not counted,
// the team kept for the rest of a cycle only if its median is faster by the margin; the cycle
// doubles while the answer holds and restarts short when it changes; nothing measured for one
// thread or under TeamUse::kAlways.
#include "team_choice.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace rods {
namespace {

constexpr std::int64_t kHalf = TeamChoice::kProbe / 2;

// Runs one cycle of `length` steps for 2 requested threads, timing team steps at `team_s` and
// inline steps at `inline_s` (the first kWarm of each probe block at 1 s, which must not count).
// Returns how many of the cycle's steps ran on the team.
std::int64_t run_cycle(TeamChoice& choice, std::int64_t length, double team_s, double inline_s) {
  std::int64_t on_team = 0;
  for (std::int64_t k = 0; k < length; ++k) {
    const std::int64_t used = choice.threads_for_next_step(2, TeamUse::kMeasured);
    EXPECT_TRUE(used == 1 || used == 2) << used;
    if (k < TeamChoice::kProbe) {
      const bool team_block = (k / TeamChoice::kBlock) % 2 == 0;
      EXPECT_EQ(used, team_block ? 2 : 1) << "step " << k << " of the probe";
    }
    EXPECT_EQ(choice.probing(), k < TeamChoice::kProbe) << "step " << k;
    const bool warm = k < TeamChoice::kProbe && k % TeamChoice::kBlock < TeamChoice::kWarm;
    // Outside the probe the engine passes no time; a stray one must not count.
    const double outside = k >= TeamChoice::kProbe ? 1.0 : 0.0;
    choice.record(used, warm ? 1.0 : outside + (used > 1 ? team_s : inline_s));
    on_team += used > 1 ? 1 : 0;
  }
  return on_team;
}

TEST(TeamChoice, KeepsTheFasterSideAndProbesLessOftenWhileTheAnswerHolds) {
  TeamChoice choice;
  EXPECT_TRUE(choice.team_pays());  // until measured
  // The team slower: only the probe's team half runs on it. A cycle's probe sets its length:
  // the first changed the choice (kMinCycle), each confirming one doubles the last length.
  EXPECT_EQ(run_cycle(choice, TeamChoice::kMinCycle, 2e-4, 1e-4), kHalf);
  EXPECT_FALSE(choice.team_pays());
  EXPECT_EQ(run_cycle(choice, 2 * TeamChoice::kMinCycle, 2e-4, 1e-4), kHalf);
  EXPECT_EQ(run_cycle(choice, 4 * TeamChoice::kMinCycle, 2e-4, 1e-4), kHalf);
  // The team faster now (the host moved the vCPUs): after the probe every step but the inline
  // half, in a short cycle again.
  EXPECT_EQ(run_cycle(choice, TeamChoice::kMinCycle, 1e-4, 2e-4), TeamChoice::kMinCycle - kHalf);
  EXPECT_TRUE(choice.team_pays());
  EXPECT_EQ(run_cycle(choice, 2 * TeamChoice::kMinCycle, 1e-4, 2e-4), 2 * TeamChoice::kMinCycle - kHalf);
}

TEST(TeamChoice, TheLongestCycleIsBounded) {
  TeamChoice choice;
  EXPECT_EQ(run_cycle(choice, TeamChoice::kMinCycle, 2e-4, 1e-4), kHalf);  // the first change
  std::int64_t length = TeamChoice::kMinCycle;
  for (int k = 0; k < 6; ++k) {
    length = std::min(2 * length, TeamChoice::kMaxCycle);
    EXPECT_EQ(run_cycle(choice, length, 2e-4, 1e-4), kHalf) << "cycle " << k << " of " << length;
  }
  EXPECT_EQ(length, TeamChoice::kMaxCycle);
}

TEST(TeamChoice, ANearTieKeepsOneThread) {
  TeamChoice choice;
  // The team 2 % faster, within the margin: one thread is kept (it leaves the other core free).
  EXPECT_EQ(run_cycle(choice, TeamChoice::kMinCycle, 0.98e-4, 1e-4), kHalf);
  EXPECT_FALSE(choice.team_pays());
  // 10 % faster: the team (the choice changed, so the cycle is short).
  EXPECT_EQ(run_cycle(choice, TeamChoice::kMinCycle, 0.9e-4, 1e-4), TeamChoice::kMinCycle - kHalf);
  EXPECT_TRUE(choice.team_pays());
}

TEST(TeamChoice, OneThreadOrAlwaysMeasuresNothing) {
  TeamChoice choice;
  for (int k = 0; k < 100; ++k) EXPECT_EQ(choice.threads_for_next_step(1, TeamUse::kMeasured), 1);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(choice.threads_for_next_step(3, TeamUse::kAlways), 3);
  EXPECT_EQ(resolve_team_use("auto"), TeamUse::kMeasured);
  EXPECT_EQ(resolve_team_use("always"), TeamUse::kAlways);
  try {
    (void)resolve_team_use("never");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'never' is not one of auto, always"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rods
