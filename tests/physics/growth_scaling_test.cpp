// The contact law in units of the growth stress (contact_scales_with_growth, MODEL.md §3): at
// μ = 0 a channel growing at a = 1/2 with dt × 2 is the a = 1 channel in a time unit twice as
// long — every scaled quantity is the a = 1 one times a power of two, so the equality is exact:
// the same positions, angles, lengths and rods bit for bit, velocities × 1/2, forces × 1/4.
// Off, the same change of a gives another colony (issue 10's T2 failure: slower growth against
// fixed contacts is a hotter colony).
#include <gtest/gtest.h>

#include <cmath>

#include "rods/world.hpp"
#include "../support/test_world.hpp"

namespace rods {
namespace {

// A 20 × 30 channel of short rods without drag, growing at a; every time scaled by 1/a.
Params channel(double a, bool scaled) {
  Params p = testing::small_channel();
  p.Lz = 30;
  p.ell0 = 2.0;
  p.mu = 0.0;
  p.a = a;
  p.contact_scales_with_growth = scaled;
  for (double* time : {&p.dt, &p.sample_interval}) *time /= a;
  return p;
}

TEST(GrowthScaling, HalfTheGrowthRateIsTheSameChannelInTwiceTheTime) {
  World fast(channel(1.0, true));
  World slow(channel(0.5, true));
  const std::int64_t steps = 30000;  // t = 6 at a = 1: filled, dividing, leaving, in contact
  fast.run_steps(steps);
  slow.run_steps(steps);
  const RodStore& f = fast.state().rods;
  const RodStore& s = slow.state().rods;
  ASSERT_GT(fast.state().divisions, 100);
  ASSERT_GT(fast.state().exits_low + fast.state().exits_high, 10);
  ASSERT_GT(fast.timings().contacts, 0);
  ASSERT_EQ(f.size(), s.size());
  EXPECT_EQ(slow.state().divisions, fast.state().divisions);
  EXPECT_EQ(slow.state().time, 2.0 * fast.state().time);
  for (std::size_t i = 0; i < f.size(); ++i) {
    ASSERT_EQ(s.id[i], f.id[i]) << i;
    ASSERT_EQ(s.x[i], f.x[i]) << "rod " << f.id[i];
    ASSERT_EQ(s.z[i], f.z[i]) << "rod " << f.id[i];
    ASSERT_EQ(s.theta[i], f.theta[i]) << "rod " << f.id[i];
    ASSERT_EQ(s.length[i], f.length[i]) << "rod " << f.id[i];
    ASSERT_EQ(s.vx[i], 0.5 * f.vx[i]) << "rod " << f.id[i];
    ASSERT_EQ(s.omega[i], 0.5 * f.omega[i]) << "rod " << f.id[i];
    ASSERT_EQ(s.fz[i], 0.25 * f.fz[i]) << "rod " << f.id[i];
  }
  EXPECT_EQ(slow.observables().Q, fast.observables().Q);
  EXPECT_EQ(slow.observables().sigma_paper.zz, 0.25 * fast.observables().sigma_paper.zz);
}

TEST(GrowthScaling, WithTheSwitchOffTheContactsDoNotFollowTheGrowthRate) {
  World fast(channel(1.0, false));
  World slow(channel(0.5, false));
  fast.run_steps(30000);
  slow.run_steps(30000);
  // a = 1 is the same either way (the factors are exactly 1); a = 1/2 is another colony.
  World scaled_fast(channel(1.0, true));
  scaled_fast.run_steps(30000);
  EXPECT_EQ(scaled_fast.state_hash(), fast.state_hash());
  const RodStore& f = fast.state().rods;
  const RodStore& s = slow.state().rods;
  bool differs = f.size() != s.size();
  for (std::size_t i = 0; !differs && i < f.size(); ++i) differs = s.x[i] != f.x[i];
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace rods
