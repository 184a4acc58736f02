// The store's spatial order (rods/spatial_order.hpp): the sort key, the rows by id, and a World
// that sorts — the same trajectory for any thread count and across a restart, the physics of
// the unsorted store up to the rounding of sums, and daughters' ids independent of row order.
#include "rods/spatial_order.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <vector>

#include "rods/world.hpp"
#include "../support/test_world.hpp"

namespace rods {
namespace {

TEST(SpatialOrder, SlabsOfUnitHeightThenXThenId) {
  // id: z, x — slabs floor(z): −1 (ids 4), 0 (ids 1, 2, 5), 3 (id 3).
  const WorldState s = testing::make_state({testing::make_rod(1, 2.0, 0.9, 0, 3),
                                            testing::make_rod(2, -1.0, 0.1, 0, 3),
                                            testing::make_rod(3, 0.0, 3.5, 0, 3),
                                            testing::make_rod(4, 5.0, -0.2, 0, 3),
                                            testing::make_rod(5, -1.0, 0.6, 0, 3)});
  const std::vector<std::size_t> order = spatial_order(s.rods);
  std::vector<std::int64_t> ids;
  for (std::size_t row : order) ids.push_back(s.rods.id[row]);
  // Slab −1: id 4; slab 0 by x: ids 2 and 5 at x = −1 (tie broken by id), then id 1; slab 3: id 3.
  EXPECT_EQ(ids, (std::vector<std::int64_t>{4, 2, 5, 1, 3}));
  EXPECT_FALSE(is_identity(order));
}

TEST(SpatialOrder, RowsByIdAndTheIdentity) {
  WorldState s = testing::make_state({testing::make_rod(7, 0, 0, 0, 3), testing::make_rod(2, 0, 1, 0, 3),
                                      testing::make_rod(5, 0, 2, 0, 3)});
  EXPECT_EQ(rows_by_id(s.rods), (std::vector<std::size_t>{1, 2, 0}));
  s.rods.permute({1, 2, 0});
  EXPECT_EQ(s.rods.id, (std::vector<std::int64_t>{2, 5, 7}));
  EXPECT_EQ(s.rods.z, (std::vector<double>{1, 2, 0}));  // every column moved with the id
  EXPECT_TRUE(is_identity(rows_by_id(s.rods)));
}

TEST(CheckState, IdsInAnyOrderButNeverTwice) {
  WorldState s = testing::make_state({testing::make_rod(3, 0, 0, 0, 3), testing::make_rod(1, 0, 5, 0, 3)});
  s.next_id = 4;
  EXPECT_EQ(check_state(s, 55.0), "");
  s.rods.id[1] = 3;
  EXPECT_NE(check_state(s, 55.0).find("unique"), std::string::npos);
}

// A small channel twice as long as wide, with divisions and outflow.
Params busy_channel() {
  Params p = testing::small_channel();
  p.Lz = 40.0;
  p.N0 = 16;
  return p;
}

// The same channel filled (t = 8: ~140 rods, ~30 contacts, dividing and leaving) with the sort
// off, so in id order; computed once. Its step is a multiple of 500: a World built from it
// with the sort on sorts at its first step.
const WorldState& filled_state() {
  static const WorldState state = [] {
    Params p = busy_channel();
    p.spatial_sort_interval = 0;
    World w(p);
    w.run_steps(40000);
    return w.state();
  }();
  return state;
}

std::map<std::int64_t, std::vector<double>> rods_by_id(const RodStore& r) {
  std::map<std::int64_t, std::vector<double>> out;
  for (std::size_t i = 0; i < r.size(); ++i) out[r.id[i]] = {r.x[i], r.z[i], r.theta[i], r.length[i]};
  return out;
}

TEST(SpatialOrder, AWorldSortsItsStoreOnTheIntervalAndKeepsTheOrderInBetween) {
  Params p = busy_channel();
  World w(p, filled_state());
  w.run_steps(500);
  // At the start of the 500th step the store was sorted; within the step rods moved by far less than
  // a slab, divisions appended daughters and outflow removed rows in order. The rows before the
  // first daughter are in spatial order up to the step's motion: sorted by slab.
  w.step();
  const RodStore& r = w.state().rods;
  ASSERT_GT(r.size(), 20u);
  std::size_t out_of_slab_order = 0;
  for (std::size_t i = 1; i < r.size(); ++i) {
    if (std::floor(r.z[i]) < std::floor(r.z[i - 1])) out_of_slab_order += 1;
  }
  EXPECT_LE(out_of_slab_order, 3u);  // a daughter appended, or a rod that crossed a slab edge
  EXPECT_FALSE(std::is_sorted(r.id.begin(), r.id.end()));
  // With the sort off the store stays in id order through divisions and outflow.
  p.spatial_sort_interval = 0;
  World unsorted(p, filled_state());
  unsorted.run_steps(501);
  const RodStore& u = unsorted.state().rods;
  EXPECT_TRUE(std::is_sorted(u.id.begin(), u.id.end()));
  EXPECT_GT(unsorted.state().divisions, 0);
}

TEST(SpatialOrder, SameTrajectoryForAnyThreadCountAndAcrossARestartOverASort) {
  Params p = busy_channel();
  World straight(p, filled_state());
  straight.run_steps(700);
  for (std::int64_t threads : {2, 3}) {
    Params q = p;
    q.threads = threads;
    World other(q, filled_state());
    other.run_steps(700);
    EXPECT_EQ(other.state_hash(), straight.state_hash()) << threads << " threads";
  }
  // Restart 400 steps in from the state alone (as a checkpoint holds it), across the sort at 500.
  World first(p, filled_state());
  first.run_steps(400);
  World resumed(p, first.state());
  resumed.run_steps(300);
  EXPECT_EQ(resumed.state_hash(), straight.state_hash());
}

TEST(SpatialOrder, TheSortChangesOnlyTheRoundingOfSums) {
  // From the filled channel, sorted and unsorted: the same daughters (ids and random draws do
  // not depend on the row order) and the same rods to rounding after 500 steps of contacts,
  // divisions and outflow (a permutation mix-up would move rods by whole forces).
  Params p = busy_channel();
  World sorted(p, filled_state());
  p.spatial_sort_interval = 0;
  World unsorted(p, filled_state());
  sorted.run_steps(500);
  unsorted.run_steps(500);
  ASSERT_GT(unsorted.timings().contacts, 30 * 500);  // a filled channel, in contact throughout
  ASSERT_GT(unsorted.state().divisions, filled_state().divisions);
  EXPECT_EQ(sorted.state().divisions, unsorted.state().divisions);
  EXPECT_EQ(sorted.state().next_id, unsorted.state().next_id);
  const auto a = rods_by_id(sorted.state().rods);
  const auto b = rods_by_id(unsorted.state().rods);
  ASSERT_EQ(a.size(), b.size());
  double largest = 0.0;
  for (const auto& [id, va] : a) {
    const auto it = b.find(id);
    ASSERT_NE(it, b.end()) << "rod " << id << " only in the sorted run";
    for (std::size_t k = 0; k < va.size(); ++k) largest = std::max(largest, std::fabs(va[k] - it->second[k]));
  }
  EXPECT_LT(largest, 1e-8);
  EXPECT_NE(sorted.state_hash(), unsorted.state_hash());  // the bits do differ
}

}  // namespace
}  // namespace rods
