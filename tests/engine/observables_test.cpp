// Observables of MODEL.md §8 on arrangements with known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "../support/test_world.hpp"
#include "observables.hpp"

namespace rods {
namespace {

Observables observe(const Params& p, const std::vector<Rod>& rods) {
  Observables o;
  compute_state_observables(p, testing::make_state(rods), o);
  return o;
}

TEST(Observables, NematicOrderOfAlignedCrossedAndTiltedRods) {
  const Params p;
  std::vector<Rod> along_z, along_x, crossed, tilted;
  for (int k = 0; k < 10; ++k) {
    along_z.push_back(testing::make_rod(k, -20 + 4 * k, 0, M_PI / 2, 4));
    along_x.push_back(testing::make_rod(k, 0, -20 + 4 * k, 0, 4));
    crossed.push_back(testing::make_rod(k, 0, -20 + 4 * k, k % 2 == 0 ? 0 : M_PI / 2, 4));
    tilted.push_back(testing::make_rod(k, 0, -20 + 4 * k, M_PI / 2 + 0.3, 4));
  }
  Observables o = observe(p, along_z);
  EXPECT_NEAR(o.Q, 1.0, 1e-15);
  EXPECT_NEAR(o.director_angle, 0.0, 1e-15);
  EXPECT_NEAR(o.nematic_xx, -0.5, 1e-15);
  o = observe(p, along_x);
  EXPECT_NEAR(o.Q, 1.0, 1e-15);
  EXPECT_NEAR(std::fabs(o.director_angle), M_PI / 2, 1e-12);
  EXPECT_NEAR(o.nematic_xx, 0.5, 1e-15);
  EXPECT_NEAR(observe(p, crossed).Q, 0.0, 1e-15);
  o = observe(p, tilted);
  EXPECT_NEAR(o.Q, 1.0, 1e-14);
  EXPECT_NEAR(o.director_angle, 0.3, 1e-12);
  EXPECT_NEAR(o.nematic_xz, 0.5 * std::sin(2 * (M_PI / 2 + 0.3)), 1e-14);
}

TEST(Observables, CountsLengthsAndPackingFraction) {
  const Params p;
  const Observables o = observe(p, {testing::make_rod(0, 0, 0, 0, 5), testing::make_rod(4, 3, 3, 0, 7)});
  EXPECT_EQ(o.n_rods, 2);
  EXPECT_DOUBLE_EQ(o.mean_length, 6.0);
  EXPECT_NEAR(o.packing_fraction, ((5 - 1 + M_PI / 4) + (7 - 1 + M_PI / 4)) / (55.0 * 55.0), 1e-15);
}

TEST(Observables, ColumnsCountRodsCrossingEachLine) {
  // Three rods along z spanning the channel: every line z = const is crossed three times. A
  // fourth, transverse rod at z = 0 adds one crossing on the lines |z| ≤ 0.5 only, so the
  // median stays 3.
  const Params p;
  std::vector<Rod> rods = {testing::make_rod(0, -2, 0, M_PI / 2, 52),
                           testing::make_rod(1, 0, 0, M_PI / 2, 52),
                           testing::make_rod(2, 2, 0, M_PI / 2, 52)};
  Observables o = observe(p, rods);
  EXPECT_EQ(o.n_columns, 3.0);
  EXPECT_EQ(o.n_columns_q1, 3.0);
  EXPECT_EQ(o.n_columns_q3, 3.0);
  rods.push_back(testing::make_rod(3, 10, 0.2, 0, 6));
  o = observe(p, rods);
  EXPECT_EQ(o.n_columns, 3.0);
  // Only the lower half of the channel covered by a fourth rod: quartiles split.
  rods.back() = testing::make_rod(3, 10, -12, M_PI / 2, 23);
  o = observe(p, rods);
  EXPECT_EQ(o.n_columns_q1, 3.0);
  EXPECT_EQ(o.n_columns_q3, 4.0);
}

TEST(Observables, VelocityProfileAveragesPerBin) {
  Params p;
  p.profile_bins = 5;  // bins of width 11 over [−27.5, 27.5]
  std::vector<Rod> rods = {testing::make_rod(0, 0, -20, 0, 4), testing::make_rod(1, 3, -21, 0, 4),
                           testing::make_rod(2, 0, 20, 0, 4)};
  rods[0].vz = 1.0;
  rods[1].vz = 3.0;
  rods[2].vz = -5.0;
  rods[2].vx = 0.5;
  const Observables o = observe(p, rods);
  ASSERT_EQ(o.profile_vz.size(), 5u);
  EXPECT_EQ(o.profile_count[0], 2);
  EXPECT_DOUBLE_EQ(o.profile_vz[0], 2.0);
  EXPECT_DOUBLE_EQ(o.profile_vz[4], -5.0);
  EXPECT_DOUBLE_EQ(o.profile_vx[4], 0.5);
  EXPECT_DOUBLE_EQ(o.profile_z[2], 0.0);
}

TEST(Observables, StressOfAStaticPressedPairFromTheWorld) {
  // Two rods along z pressed side by side with overlap δ, at rest, no drag: the first step
  // evaluates F = k_n δ^{3/2} at the initial positions. Each rod contributes r_x F_x =
  // −(1−δ)/2 · F, so σ_xx(paper) = −(1−δ)F/(2 Lx Lz), Love twice that, P_x = −σ_xx > 0.
  Params p = testing::open_space(40, 40);
  p.mu = 0;
  p.sample_interval = p.dt;
  const double delta = 2e-3;
  World w(p, testing::make_state({testing::make_rod(0, 0, 0, M_PI / 2, 6),
                                  testing::make_rod(1, 1 - delta, 0, M_PI / 2, 6)}));
  w.step();
  ASSERT_TRUE(w.sampled_last_step());
  const Observables& o = w.observables();
  const double f = 2e6 * std::pow(delta, 1.5);
  const double expected = -(1 - delta) * f / (2 * 40.0 * 40.0);
  EXPECT_NEAR(o.sigma_paper.xx, expected, 1e-9 * std::fabs(expected));
  EXPECT_NEAR(o.sigma_love.xx, 2 * expected, 1e-9 * std::fabs(expected));
  EXPECT_NEAR(o.pressure_x, -expected, 1e-9 * std::fabs(expected));
  EXPECT_NEAR(o.sigma_paper.zz, 0.0, 1e-12 * f);
  // Both centres in the same grid cell (4×4 cells of the 40×40 channel): the whole stress.
  double field_sum = 0;
  for (double v : o.field_xx) field_sum += v;
  const double cell_area = (40.0 / 10) * (40.0 / 10);
  EXPECT_NEAR(field_sum * 2 * cell_area, expected * 2 * 40 * 40, 1e-9 * std::fabs(f));
  EXPECT_NEAR(o.max_overlap, delta, 1e-9);
}

TEST(Observables, RodsBeyondTheOpenEndsAreOutsideTheVolume) {
  Params p;
  VirialField v;
  v.resize(2);
  v.z = {0.0, 30.0};  // the second centre is beyond L = 27.5
  v.xx = {-1.0, -100.0};
  Observables o;
  accumulate_stress(p, v, o);
  EXPECT_DOUBLE_EQ(o.sigma_paper.xx, -1.0 / (2 * 55.0 * 55.0));
}

}  // namespace
}  // namespace rods
