// The overdamped dynamics of MODEL.md §6 (switch `overdamped`): v = F/(μ m), ω = τ/(μ I) with the
// contact and wall forces, explicit Euler.
#include <gtest/gtest.h>

#include <cmath>

#include "../support/test_world.hpp"

namespace rods {
namespace {

Params overdamped_open_space(double mu, double dt) {
  Params p = testing::open_space(100, 100);
  p.overdamped = true;
  p.mu = mu;
  p.dt = dt;
  p.sample_interval = 1.0;
  return p;
}

// Separation of two overlapping disks (l = d, m = 1) pushed apart by F = k δ^{3/2}: each moves
// at F/(μ m), so dδ/dt = −2 k δ^{3/2}/(μ m) and δ(t)^{-1/2} = δ0^{-1/2} + k t/(μ m).
double overlap_after(double t_end, double dt) {
  Params p = overdamped_open_space(1.0, dt);
  p.k_n = 2e3;
  p.gamma_n = 220.0;  // left out by the overdamped dynamics: the closed form must still hold
  World w(p,
          testing::make_state({testing::make_rod(0, -0.45, 0, 0, 1.0), testing::make_rod(1, 0.45, 0, 0, 1.0)}));
  w.evaluate_forces();
  while (w.state().time + 0.5 * dt < t_end) w.step();
  const RodStore& r = w.state().rods;
  return 1.0 - (r.x[1] - r.x[0]);
}

TEST(Overdamped, OverlappingDisksSeparateAsTheClosedForm) {
  const double k = 2e3, mu = 1.0, m = 1.0, delta0 = 0.1, t = 2e-3;
  const double exact = std::pow(std::pow(delta0, -0.5) + k * t / (mu * m), -2.0);
  const double coarse = overlap_after(t, 2e-5);
  const double fine = overlap_after(t, 1e-5);
  // Explicit Euler is first order: the error halves with dt, and the fine run is within 2 %.
  EXPECT_NEAR(fine, exact, 0.02 * exact) << fine << " vs " << exact;
  const double ratio = std::fabs(coarse - exact) / std::fabs(fine - exact);
  EXPECT_GT(ratio, 1.7) << coarse << " " << fine << " " << exact;
  EXPECT_LT(ratio, 2.3) << coarse << " " << fine << " " << exact;
}

TEST(Overdamped, AForceFreeRodDoesNotCoastAndGrowsInPlace) {
  // Without contacts the velocity is F/(μ m) = 0 whatever velocity the state held: no inertia.
  Params p = overdamped_open_space(0.3, 1e-4);
  Rod rod = testing::make_rod(0, 1.0, 2.0, 0.4, 3.0, 1.0);
  rod.vx = 5.0;
  rod.omega = 2.0;
  World w(p, testing::make_state({rod}));
  w.evaluate_forces();
  w.run_steps(1000);
  const RodStore& r = w.state().rods;
  EXPECT_EQ(r.x[0], 1.0);
  EXPECT_EQ(r.z[0], 2.0);
  EXPECT_EQ(r.theta[0], 0.4);
  EXPECT_EQ(r.vx[0], 0.0);
  EXPECT_NEAR(r.length[0], 3.0 * std::exp(0.1), 1e-12);
}

TEST(Overdamped, MuZeroUsesTheFloorAndTheSameBitsForAnyThreadCount) {
  // A small filling channel at μ = 0 (mobility 1/floor) with divisions: 1 and 2 threads agree.
  auto run = [](std::int64_t threads) {
    Params p;
    p.Lx = 12;
    p.Lz = 20;
    p.N0 = 4;
    p.mu = 0.0;
    p.overdamped = true;
    p.overdamped_mu_floor = 0.5;
    p.k_n = 2e4;
    p.dt = 2e-5;
    p.threads = threads;
    World w(p);
    w.run_until(0.6);
    EXPECT_GT(w.state().divisions, 0);
    return w.state_hash();
  };
  EXPECT_EQ(run(1), run(2));
}

}  // namespace
}  // namespace rods
