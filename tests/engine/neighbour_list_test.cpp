// The neighbour-list contract: every pair closer than d + skin at build time is listed in both
// rows; partial updates under arbitrary motion keep every pair closer than d listed; remapping
// after division and removal keeps the lists consistent.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "neighbour_list.hpp"

namespace rods {
namespace {

std::vector<ContactBody> random_bodies(std::mt19937_64& rng, int n, double box) {
  std::uniform_real_distribution<double> pos(-box, box), angle(-M_PI, M_PI), h(0.0, 3.5);
  std::vector<ContactBody> out;
  for (int k = 0; k < n; ++k) {
    const double th = angle(rng);
    out.push_back({pos(rng), pos(rng), std::cos(th), std::sin(th), h(rng), 0, 0, 0, 0, 1});
  }
  return out;
}

double axis_distance(const ContactBody& a, const ContactBody& b) {
  return std::sqrt(closest_points(segment_of(a), segment_of(b)).distance2);
}

bool listed(const NeighbourList& list, std::size_t i, std::size_t j) {
  const std::int32_t* row = list.partners(i);
  return std::binary_search(row, row + list.partner_count(i), static_cast<std::int32_t>(j));
}

void expect_rows_sorted_and_symmetric(const NeighbourList& list) {
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::int32_t* row = list.partners(i);
    EXPECT_TRUE(std::is_sorted(row, row + list.partner_count(i)));
    for (std::int32_t k = 0; k < list.partner_count(i); ++k) {
      EXPECT_NE(static_cast<std::size_t>(row[k]), i);
      EXPECT_TRUE(listed(list, static_cast<std::size_t>(row[k]), i)) << i << " " << row[k];
    }
  }
}

TEST(NeighbourList, RebuildListsExactlyThePairsWithinCutoff) {
  std::mt19937_64 rng(1);
  const auto bodies = random_bodies(rng, 400, 25.0);
  NeighbourList list;
  const double skin = 0.5;
  list.rebuild_all(bodies, skin, 2);
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    for (std::size_t j = 0; j < bodies.size(); ++j) {
      if (i == j) continue;
      EXPECT_EQ(listed(list, i, j), axis_distance(bodies[i], bodies[j]) < 1.0 + skin) << i << "," << j;
    }
  }
  expect_rows_sorted_and_symmetric(list);
}

TEST(NeighbourList, PartialUpdatesNeverMissAContact) {
  // Random walks with rotation and growth, reporting each step's motion bound like the engine
  // does: at every step every pair closer than d must be listed.
  std::mt19937_64 rng(2);
  auto bodies = random_bodies(rng, 300, 15.0);
  NeighbourList list;
  const double skin = 0.4;
  list.rebuild_all(bodies, skin, 1);
  std::normal_distribution<double> step(0.0, 0.02);
  std::uniform_real_distribution<double> fast(0.0, 1.0);
  std::size_t rebuilt = 0;
  for (int s = 0; s < 300; ++s) {
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      ContactBody& b = bodies[i];
      const double scale = i % 10 == 0 ? 5.0 : 1.0;  // some rods move much faster
      const double dx = scale * step(rng), dz = scale * step(rng), dth = step(rng);
      const double dh = 0.01 * fast(rng);
      b.x += dx;
      b.z += dz;
      const double th = std::atan2(b.uz, b.ux) + dth;
      b.ux = std::cos(th);
      b.uz = std::sin(th);
      list.add_motion(i, std::sqrt(dx * dx + dz * dz) + b.h * std::fabs(dth) + dh);
      b.h += dh;
    }
    rebuilt += list.update(bodies, skin, 2);
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      for (std::size_t j = i + 1; j < bodies.size(); ++j) {
        if (axis_distance(bodies[i], bodies[j]) < 1.0) {
          ASSERT_TRUE(listed(list, i, j) && listed(list, j, i)) << "step " << s << " pair " << i << "," << j;
        }
      }
    }
  }
  EXPECT_GT(rebuilt, 0u);  // the test exercised partial rebuilds
  expect_rows_sorted_and_symmetric(list);
}

TEST(NeighbourList, RemapAfterDivisionAndRemoval) {
  // Three rods in a row, all mutual partners: 0 survives, 1 divides into daughters (new 1, 2),
  // 2 is removed.
  std::vector<ContactBody> bodies = {{0, 0, 1, 0, 1, 0, 0, 0, 0, 1},
                                     {0, 1, 1, 0, 1, 0, 0, 0, 0, 1},
                                     {0, 2, 1, 0, 1, 0, 0, 0, 0, 1}};
  NeighbourList list;
  list.rebuild_all(bodies, 1.5, 1);
  ASSERT_EQ(list.partner_count(0), 2);
  list.add_motion(1, 0.1);
  const std::vector<std::int32_t> new_index = {0, -1, -1};
  const std::vector<std::int32_t> first = {-1, 1, -1}, second = {-1, 2, -1};
  list.remap(new_index, first, second, 3);
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list.partner_count(0), 2);        // both daughters
  EXPECT_TRUE(listed(list, 0, 1) && listed(list, 0, 2));
  EXPECT_TRUE(listed(list, 1, 2) && listed(list, 2, 1));  // siblings
  EXPECT_EQ(list.partner_count(1), 2);        // rod 0 and the sibling; not the removed rod
  EXPECT_EQ(list.motion_bound(1), 0.1);       // inherited from the parent
  expect_rows_sorted_and_symmetric(list);
}

TEST(NeighbourList, ThreadCountDoesNotChangeTheLists) {
  std::mt19937_64 rng(4);
  const auto bodies = random_bodies(rng, 500, 20.0);
  NeighbourList one, two;
  one.rebuild_all(bodies, 0.5, 1);
  two.rebuild_all(bodies, 0.5, 2);
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    ASSERT_EQ(one.partner_count(i), two.partner_count(i));
    EXPECT_TRUE(std::equal(one.partners(i), one.partners(i) + one.partner_count(i), two.partners(i)));
  }
}

}  // namespace
}  // namespace rods
