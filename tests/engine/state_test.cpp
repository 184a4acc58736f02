// State hash and state invariants.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "../support/test_world.hpp"
#include "rods/world_state.hpp"

namespace rods {
namespace {

TEST(StateHash, SixteenHexDigitsAndSensitiveToEveryColumnBit) {
  WorldState s = testing::make_state({testing::make_rod(0, 1, 2, 0.3, 5, 1, 8),
                                      testing::make_rod(3, -4, 5, 1.0, 6, 1, 9)});
  const std::uint64_t h = state_hash(s);
  EXPECT_EQ(hash_hex(h).size(), 16u);
  EXPECT_EQ(state_hash(s), h);
  int column = 0;
  s.rods.for_each_column([&](auto& col) {
    using T = typename std::decay_t<decltype(col)>::value_type;
    WorldState t = s;
    int c = 0;
    t.rods.for_each_column([&](auto& tc) {
      if (c++ == column) {
        // flip the lowest bit of the second rod's value
        std::uint64_t bits;
        std::memcpy(&bits, &tc[1], sizeof(bits));
        bits ^= 1u;
        std::memcpy(&tc[1], &bits, sizeof(bits));
      }
    });
    EXPECT_NE(state_hash(t), h) << "column " << column << " (" << sizeof(T) << " bytes)";
    ++column;
  });
  WorldState t = s;
  t.step += 1;
  EXPECT_NE(state_hash(t), h);
  t = s;
  t.exits_high += 1;
  EXPECT_NE(state_hash(t), h);
}

TEST(CheckState, RejectsBrokenInvariantsNamingTheRod) {
  const WorldState good = testing::make_state({testing::make_rod(0, 0, 0, 0, 5, 1, 8),
                                               testing::make_rod(1, 0, 3, 0, 5, 1, 8)});
  EXPECT_EQ(check_state(good, 55.0), "");
  WorldState bad = good;
  bad.rods.x[1] = std::nan("");
  EXPECT_NE(check_state(bad, 55.0).find("rod id 1"), std::string::npos);
  bad = good;
  bad.rods.id[1] = 0;
  EXPECT_NE(check_state(bad, 55.0).find("unique"), std::string::npos);
  bad = good;
  bad.rods.length[0] = -1;
  EXPECT_NE(check_state(bad, 55.0).find("length"), std::string::npos);
  bad = good;
  bad.next_id = 1;
  EXPECT_NE(check_state(bad, 55.0).find("next_id"), std::string::npos);
  bad = good;
  bad.rods.vx.pop_back();
  EXPECT_NE(check_state(bad, 55.0).find("columns"), std::string::npos);
  EXPECT_THROW(World(Params{}, bad), std::invalid_argument);
}

}  // namespace
}  // namespace rods
