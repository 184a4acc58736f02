// MODEL.md §10 checks 2 (dynamic part) and 3: head-on collisions of disk-like rods and a
// sliding pair at the Coulomb cap.
#include <gtest/gtest.h>

#include <cmath>

#include "../support/test_world.hpp"
#include "rods/contact_geometry.hpp"

namespace rods {
namespace {

// Two disks (l = d, h = 0) approaching head-on along x at ±v0; no drag, no growth.
World head_on(double v0, double dt, double gamma_n) {
  Params p = testing::open_space(100, 100);
  p.mu = 0;
  p.dt = dt;
  p.gamma_n = gamma_n;
  p.sample_interval = 1.0;
  Rod left = testing::make_rod(0, -0.6, 0, 0, 1.0);
  Rod right = testing::make_rod(1, 0.6, 0, 0, 1.0);
  left.vx = v0;
  right.vx = -v0;
  return World(p, testing::make_state({left, right}));
}

// Kinetic plus Hertz elastic energy (2/5) k_n δ^{5/2}.
double total_energy(const World& w) {
  const RodStore& r = w.state().rods;
  const double delta = std::max(0.0, 1.0 - std::fabs(r.x[1] - r.x[0]));
  return testing::kinetic_energy(w) + 0.4 * w.params().k_n * std::pow(delta, 2.5);
}

double max_energy_error(double dt) {
  World w = head_on(1.0, dt, 0.0);
  const double e0 = total_energy(w);
  double worst = 0;
  while (w.state().time < 0.2) {  // the contact lasts ~6e-3; the disks start 0.2 apart
    w.step();
    worst = std::max(worst, std::fabs(total_energy(w) - e0) / e0);
  }
  EXPECT_LT(w.state().rods.vx[0], 0.0);  // they did bounce
  return worst;
}

TEST(HeadOnCollision, ElasticEnergyIsConservedToSecondOrderInDt) {
  // Velocity Verlet is symplectic: the energy error is bounded and scales as dt². Halving dt
  // must divide it by ~4; we accept 3..5 (the contact is resolved by ~30 steps, so higher
  // orders contribute a few percent).
  const double coarse = max_energy_error(4e-4);
  const double fine = max_energy_error(2e-4);
  EXPECT_LT(fine, 1e-2);
  EXPECT_GT(coarse / fine, 3.0) << coarse << " " << fine;
  EXPECT_LT(coarse / fine, 5.0) << coarse << " " << fine;
}

double restitution(double v0) {
  World w = head_on(v0, 2e-4, 220.0);
  while (w.state().time < 0.6 / v0 + 0.05) w.step();
  return -w.state().rods.vx[0] / v0;
}

TEST(HeadOnCollision, DampedRestitutionIsBelowOneAndFallsWithImpactSpeed) {
  const double slow = restitution(0.1), mid = restitution(1.0), fast = restitution(10.0);
  EXPECT_LT(slow, 1.0);
  EXPECT_GT(fast, 0.0);
  EXPECT_GT(slow, mid);
  EXPECT_GT(mid, fast);
}

TEST(HeadOnCollision, MomentumIsExchangedSymmetrically) {
  World w = head_on(2.0, 2e-4, 220.0);
  while (w.state().time < 0.3) w.step();
  EXPECT_NEAR(w.state().rods.vx[0] + w.state().rods.vx[1], 0.0, 1e-12);
}

TEST(SlidingPair, TangentialForceSitsAtTheCoulombCapAndDecelerates) {
  // Two parallel rods along z pressed side by side (δ = 2e-3), the right one sliding along z at
  // 5 d/time. The viscous estimate γ_t m_eff √δ |v_t| ≈ 2e4 far exceeds ν F_n ≈ 90, so friction
  // sits exactly at the cap |F_t| = ν F_n and opposes the sliding; the relative velocity falls
  // by ν ∫F_n dt (1/m_i + 1/m_j).
  Params p = testing::open_space(100, 100);
  p.mu = 0;
  p.nu_cc = 0.5;
  p.sample_interval = 1.0;
  const double delta = 2e-3;
  Rod left = testing::make_rod(0, 0, 0, M_PI / 2, 6.0);
  Rod right = testing::make_rod(1, 1 - delta, 0, M_PI / 2, 6.0);
  right.vz = 5.0;
  World w(p, testing::make_state({left, right}));
  w.evaluate_forces();
  const double v_rel0 = right.vz - left.vz;
  double impulse = 0.0;  // ∫ F_n dt with the trapezoid rule of velocity Verlet
  // Decompose the right rod's force along the contact normal, from the positions at which the
  // force was evaluated (the positions at the end of the step).
  auto normal_and_tangential = [](const RodStore& r) {
    auto seg = [&](std::size_t i) {
      return Segment{{r.x[i], r.z[i]}, {std::cos(r.theta[i]), std::sin(r.theta[i])},
                     0.5 * (r.length[i] - 1.0)};
    };
    const ClosestPoints cp = closest_points(seg(1), seg(0));
    const Vec2 gap = cp.on_a - cp.on_b;
    const Vec2 n = (1.0 / std::sqrt(norm2(gap))) * gap;
    const Vec2 f{r.fx[1], r.fz[1]};
    const double fn = dot(f, n);
    return std::pair<double, Vec2>{fn, f - fn * n};
  };
  double fn_prev = normal_and_tangential(w.state().rods).first;
  int steps_in_contact = 0;
  for (int k = 0; k < 200; ++k) {
    w.step();
    const RodStore& r = w.state().rods;
    if (r.fx[1] == 0.0) break;
    const auto [fn, ft] = normal_and_tangential(r);
    ++steps_in_contact;
    EXPECT_NEAR(std::sqrt(norm2(ft)), 0.5 * fn, 1e-9 * fn);
    EXPECT_LT(ft.z, 0.0);  // opposes the right rod's upward sliding
    EXPECT_EQ(r.fz[0], -r.fz[1]);
    impulse += 0.5 * p.dt * (fn_prev + fn);
    fn_prev = fn;
  }
  ASSERT_GT(steps_in_contact, 10);
  const RodStore& r = w.state().rods;
  const double v_rel = r.vz[1] - r.vz[0];
  const double expected_drop = 0.5 * impulse * (1.0 / 6.0 + 1.0 / 6.0);
  EXPECT_NEAR(v_rel0 - v_rel, expected_drop, 0.02 * expected_drop);
}

}  // namespace
}  // namespace rods
