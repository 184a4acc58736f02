// The batch ETA (issue 14 item 27): the rods there are now times the steps left, at the recent
// rate, not the average since a start when the channel held a few rods.
#include <gtest/gtest.h>

#include "batch_eta.hpp"

namespace rods::server {
namespace {

TEST(BatchEta, IsTheCurrentRodCountTimesTheStepsLeftAtTheRecentRate) {
  // 500 rods now, 8 time units left at dt = 2e-4 (40 000 steps), 5e6 rod-steps/s: 4 s.
  EXPECT_DOUBLE_EQ(eta_seconds(2.0, 10.0, 2e-4, 500, 5e6), 4.0);
  // A channel that filled from 10 rods: twice the rods, twice the time left, whatever the past.
  EXPECT_DOUBLE_EQ(eta_seconds(2.0, 10.0, 2e-4, 1000, 5e6), 8.0);
  EXPECT_EQ(eta_seconds(10.0, 10.0, 2e-4, 500, 5e6), 0.0);
  EXPECT_LT(eta_seconds(2.0, 10.0, 2e-4, 500, 0.0), 0.0);  // no rate yet: unknown
}

}  // namespace
}  // namespace rods::server
