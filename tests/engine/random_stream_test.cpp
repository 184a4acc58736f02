// Counter-based draws: keyed, reproducible, independent of order, with the right moments.
#include <gtest/gtest.h>

#include <cmath>

#include "random_stream.hpp"

namespace rods {
namespace {

TEST(RandomStream, SameKeySameSequenceDifferentKeyDifferentSequence) {
  RandomStream a(1, 17, RandomPurpose::kGrowthRate), b(1, 17, RandomPurpose::kGrowthRate);
  RandomStream c(2, 17, RandomPurpose::kGrowthRate), d(1, 18, RandomPurpose::kGrowthRate);
  RandomStream e(1, 17, RandomPurpose::kDivisionLength);
  for (int k = 0; k < 100; ++k) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    EXPECT_NE(x, c.uniform());
    EXPECT_NE(x, d.uniform());
    EXPECT_NE(x, e.uniform());
  }
}

TEST(RandomStream, UniformAndNormalMoments) {
  // n = 2e5 draws: the mean of U(0,1) has σ = 0.29/√n = 6.5e-4, of N(0,1) σ = 2.2e-3; the
  // tolerances are 5σ.
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0, umin = 1, umax = 0;
  for (int k = 0; k < n; ++k) {
    RandomStream r(5, k, RandomPurpose::kPlacement);
    const double u = r.uniform();
    const double g = r.normal();
    su += u;
    sn += g;
    sn2 += g * g;
    umin = std::min(umin, u);
    umax = std::max(umax, u);
  }
  EXPECT_NEAR(su / n, 0.5, 5 * 6.5e-4);
  EXPECT_NEAR(sn / n, 0.0, 5 * 2.2e-3);
  EXPECT_NEAR(sn2 / n, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_GE(umin, 0.0);
  EXPECT_LT(umax, 1.0);
}

}  // namespace
}  // namespace rods
