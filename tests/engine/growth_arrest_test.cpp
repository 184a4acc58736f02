// Growth arrest under compression (MODEL.md §2, growth_arrest_overlap): the growth rate of a rod
// is a_g max(0, 1 − δ/δ_arrest) with δ its deepest overlap at the start of the step, so its
// length after one step is l0 e^{a_g (1 − δ/δ_arrest) dt} exactly; nothing changes for rods that
// touch nothing; the arrest is a function of the state, so a continuation from a copy of the state
// is the same run.
#include <gtest/gtest.h>

#include <cmath>

#include "../support/test_world.hpp"
#include "rods/world.hpp"

namespace rods {
namespace {

constexpr double kArrestAt = 0.02;  // [d]
constexpr double kRate = 0.9;       // a_g of the test rods [1/time]

// Two parallel rods along z whose axes are 1 − δ apart (overlap δ), and a third far away.
World pressed_pair(double delta, double arrest_at) {
  Params p = testing::open_space();
  p.growth_arrest_overlap = arrest_at;
  const double half_gap = 0.5 * (1.0 - delta);
  World w(p, testing::make_state({testing::make_rod(0, -half_gap, 0, M_PI / 2, 3.0, kRate),
                                  testing::make_rod(1, half_gap, 0, M_PI / 2, 3.0, kRate),
                                  testing::make_rod(2, 50, 0, M_PI / 2, 3.0, kRate)}));
  return w;
}

TEST(GrowthArrest, AnOverlapAtTheArrestValueStopsGrowthForTheStep) {
  World w = pressed_pair(kArrestAt, kArrestAt);
  w.step();
  const RodStore& r = w.state().rods;
  EXPECT_EQ(r.length[0], 3.0);
  EXPECT_EQ(r.length[1], 3.0);
  EXPECT_DOUBLE_EQ(r.length[2], 3.0 * std::exp(kRate * w.params().dt)) << "a free rod grows";
}

TEST(GrowthArrest, HalfTheArrestOverlapHalvesTheGrowthRate) {
  World w = pressed_pair(0.5 * kArrestAt, kArrestAt);
  w.step();
  const double dt = w.params().dt;
  const RodStore& r = w.state().rods;
  EXPECT_NEAR(r.length[0] / 3.0, std::exp(0.5 * kRate * dt), 1e-15);
  EXPECT_NEAR(r.length[1] / 3.0, std::exp(0.5 * kRate * dt), 1e-15);
}

TEST(GrowthArrest, OffByDefaultAndThenThePressedPairGrowsAtTheFullRate) {
  EXPECT_EQ(Params{}.growth_arrest_overlap, 0.0);
  World w = pressed_pair(kArrestAt, 0.0);
  w.step();
  EXPECT_DOUBLE_EQ(w.state().rods.length[0], 3.0 * std::exp(kRate * w.params().dt));
}

TEST(GrowthArrest, AWallOverlapArrestsTooAndSwitchingItOffLiveRestoresTheRate) {
  Params p = testing::open_space(10.0, 100.0);
  p.growth_arrest_overlap = kArrestAt;
  // A rod along z whose caps reach kArrestAt into the wall at x = +5.
  World w(p, testing::make_state({testing::make_rod(0, 4.5 + kArrestAt, 0, M_PI / 2, 3.0, kRate)}));
  w.step();
  EXPECT_EQ(w.state().rods.length[0], 3.0);
  Params off = w.params();
  off.growth_arrest_overlap = 0.0;
  w.set_params(off);
  const double before = w.state().rods.length[0];
  w.step();
  EXPECT_DOUBLE_EQ(w.state().rods.length[0], before * std::exp(kRate * w.params().dt));
}

TEST(GrowthArrest, AnIsolatedRodGrowsBitForBitAsWithoutIt) {
  Params on = testing::open_space();
  on.growth_arrest_overlap = kArrestAt;
  Params off = testing::open_space();
  const Rod rod = testing::make_rod(0, 0, 0, 0.3, 2.5, kRate);
  World a(on, testing::make_state({rod}));
  World b(off, testing::make_state({rod}));
  a.run_steps(500);
  b.run_steps(500);
  EXPECT_EQ(a.state().rods.length[0], b.state().rods.length[0]);
  EXPECT_EQ(a.state_hash(), b.state_hash());
}

TEST(GrowthArrest, AChannelRunIsTheSameForAnyThreadCountAndFromACopyOfItsState) {
  auto params_with = [](std::int64_t threads) {
    Params p = testing::small_channel();
    p.growth_arrest_overlap = 0.002;
    p.threads = threads;
    return p;
  };
  World one(params_with(1));
  one.run_until(3.0);
  World continued(params_with(1), one.state());
  one.run_until(5.0);
  continued.run_until(5.0);
  World two(params_with(2));
  two.run_until(5.0);
  EXPECT_EQ(continued.state_hash(), one.state_hash());
  EXPECT_EQ(two.state_hash(), one.state_hash());
  // The arrest acts in the filled channel: the run differs from one without it.
  Params free = params_with(1);
  free.growth_arrest_overlap = 0.0;
  World without(free);
  without.run_until(5.0);
  EXPECT_NE(without.state_hash(), one.state_hash());
}

}  // namespace
}  // namespace rods
