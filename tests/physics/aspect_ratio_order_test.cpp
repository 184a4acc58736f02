// The default model's dependence of order on the aspect ratio (docs/MODEL.md summary; issue 10's
// target T1, analysis/CALIBRATION.md): at μ = 0 short rods (ℓ0 = 2) stay disordered while long
// rods (ℓ0 = 4) align. A 25 × 25 channel after its fill, so the check costs seconds, not minutes.
#include <gtest/gtest.h>

#include "../support/block_average.hpp"
#include "rods/world.hpp"

namespace rods {
namespace {

double mean_q(double ell0, double mu) {
  Params p;
  p.Lx = 25;
  p.Lz = 25;
  p.ell0 = ell0;
  p.mu = mu;
  p.threads = 1;
  World w(p);
  w.run_until(15.0);  // filled after t ≈ 5; 10 more growth times to forget the fill
  std::vector<double> q;
  while (w.state().time + 0.5 * p.dt < 35.0) {
    w.step();
    if (w.sampled_last_step()) q.push_back(w.observables().Q);
  }
  return testing::block_average(q).mean;
}

TEST(AspectRatioOrder, ShortRodsStayDisorderedLongRodsAlign) {
  const double short_rods = mean_q(2.0, 0.0);
  const double long_rods = mean_q(4.0, 0.0);
  std::printf("<Q> at l0 = 2: %.4f, at l0 = 4: %.4f\n", short_rods, long_rods);
  // Wide margins: in this small channel the long rods are still aligning by t = 35 (⟨Q⟩ ≈ 0.98
  // measured) and the short ones are far more disordered than in the 55 × 55 channel (≈ 0.3
  // measured, against 0.86 there): the check is the contrast, not the numbers.
  EXPECT_GT(long_rods, 0.9);
  EXPECT_LT(short_rods, 0.7);
  EXPECT_GT(long_rods - short_rods, 0.2);
}

}  // namespace
}  // namespace rods
