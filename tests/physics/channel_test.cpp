// MODEL.md §10 checks 7 and 8 in the default channel: steady state, velocity profile, exit rate
// and the momentum balance of the stress code. One run, shared by the tests of this suite.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../support/block_average.hpp"
#include "../support/test_world.hpp"

namespace rods {
namespace {

struct SteadyChannel {
  Params params;
  double t_start = 15, t_end = 45;
  std::int64_t exits = 0;
  std::vector<double> n_rods, mass_density, pressure_z;
  std::vector<double> profile_sum, profile_weight;    // Σ v_z·count, Σ count per bin
  std::vector<double> profile_vx_sum;
  std::vector<double> love_zz_rows;                   // time- and x-averaged, per grid row
  double mean_q = 0;
};

const SteadyChannel& steady_channel() {
  static const SteadyChannel run = [] {
    SteadyChannel s;
    s.params.threads = 1;  // ctest runs suites in parallel on 2 cores: one thread each
    World w(s.params);
    w.run_until(s.t_start);
    const std::int64_t exits0 = w.state().exits_low + w.state().exits_high;
    const auto bins = static_cast<std::size_t>(s.params.profile_bins);
    s.profile_sum.assign(bins, 0);
    s.profile_weight.assign(bins, 0);
    s.profile_vx_sum.assign(bins, 0);
    const auto nz = static_cast<std::size_t>(s.params.stress_grid_nz);
    const auto nx = static_cast<std::size_t>(s.params.stress_grid_nx);
    s.love_zz_rows.assign(nz, 0);
    int samples = 0;
    while (w.state().time + 0.5 * s.params.dt < s.t_end) {
      w.step();
      if (!w.sampled_last_step()) continue;
      const Observables& o = w.observables();
      ++samples;
      s.n_rods.push_back(static_cast<double>(o.n_rods));
      double mass = 0;
      for (double l : w.state().rods.length) mass += l;
      s.mass_density.push_back(mass / (s.params.Lx * s.params.Lz));
      s.pressure_z.push_back(o.pressure_z);
      s.mean_q += o.Q;
      for (std::size_t b = 0; b < bins; ++b) {
        s.profile_sum[b] += o.profile_vz[b] * static_cast<double>(o.profile_count[b]);
        s.profile_vx_sum[b] += o.profile_vx[b] * static_cast<double>(o.profile_count[b]);
        s.profile_weight[b] += static_cast<double>(o.profile_count[b]);
      }
      for (std::size_t iz = 0; iz < nz; ++iz) {
        for (std::size_t ix = 0; ix < nx; ++ix) s.love_zz_rows[iz] += 2.0 * o.field_zz[iz * nx + ix];
      }
    }
    for (double& v : s.love_zz_rows) v /= static_cast<double>(samples * static_cast<int>(nx));
    s.mean_q /= samples;
    s.exits = w.state().exits_low + w.state().exits_high - exits0;
    return s;
  }();
  return run;
}

TEST(SteadyChannel, ChannelIsFullAndStationary) {
  const SteadyChannel& s = steady_channel();
  const testing::MeanError n = testing::block_average(s.n_rods);
  EXPECT_GT(n.mean, 400);  // ≈ 0.9 of Lx Lz / rod area
  // Stationary: first and second halves agree within their errors (3σ).
  const std::size_t half = s.n_rods.size() / 2;
  const auto a = testing::block_average({s.n_rods.begin(), s.n_rods.begin() + half});
  const auto b = testing::block_average({s.n_rods.begin() + half, s.n_rods.end()});
  EXPECT_LT(std::fabs(a.mean - b.mean), 3 * std::hypot(a.error, b.error) + 2.0);
}

TEST(SteadyChannel, ExitRateIsGrowthRateTimesN) {
  // In steady state every birth is balanced by an exit: rate = Λ N with Λ = ⟨a_g⟩ ≈ a. Over 30
  // time units ~16 000 exits, Poisson error 0.8 %; tolerance 4 %.
  const SteadyChannel& s = steady_channel();
  const double mean_n = testing::block_average(s.n_rods).mean;
  const double rate = static_cast<double>(s.exits) / (s.t_end - s.t_start);
  EXPECT_NEAR(rate / (s.params.a * mean_n), 1.0, 0.04) << rate << " vs " << s.params.a * mean_n;
}

TEST(SteadyChannel, VelocityProfileIsTheAffineGrowthFlow) {
  // ⟨v_z⟩(z) = a z (every rod's length grows at a, and the packing is incompressible), and
  // ⟨v_x⟩ ≈ 0. Least-squares slope through the origin over the bins with |z| < L − 2ℓ0 (away
  // from the ends where rods leave); tolerance 5 %.
  const SteadyChannel& s = steady_channel();
  const double L = 0.5 * s.params.Lz;
  const double width = 2 * L / static_cast<double>(s.params.profile_bins);
  double szv = 0, szz = 0, vx_abs = 0, weight = 0;
  for (std::size_t b = 0; b < s.profile_sum.size(); ++b) {
    const double z = -L + (static_cast<double>(b) + 0.5) * width;
    if (std::fabs(z) > L - 2 * s.params.ell0 || s.profile_weight[b] == 0) continue;
    const double vz = s.profile_sum[b] / s.profile_weight[b];
    szv += z * vz;
    szz += z * z;
    vx_abs += std::fabs(s.profile_vx_sum[b]);
    weight += s.profile_weight[b];
  }
  EXPECT_NEAR(szv / szz, s.params.a, 0.05 * s.params.a);
  EXPECT_LT(vx_abs / weight, 0.01 * s.params.a * L);
}

TEST(SteadyChannel, StressProfileMatchesTheInertialPlusDragLoad) {
  // Momentum balance (MODEL.md §9): for aligned rods moving with v_z = a z the Love stress
  // across a line z carries the inertial plus drag load of the rods beyond it,
  // σ_zz(z) = ½ ρ a (a + μ)(z² − L²). Compared row by row of the grid (cell-averaged z²), in
  // the rows away from the ends where the profile is large. Measured agreement is 1–3 %; the
  // tolerance is 8 % (the continuum assumes perfect alignment and uniform density).
  const SteadyChannel& s = steady_channel();
  ASSERT_GT(s.mean_q, 0.9) << "the reference holds for an aligned colony";
  const double L = 0.5 * s.params.Lz;
  const double rho = testing::block_average(s.mass_density).mean;
  const double a = s.params.a, mu = s.params.mu;
  const auto nz = s.love_zz_rows.size();
  const double cell = 2 * L / static_cast<double>(nz);
  for (std::size_t iz = 0; iz < nz; ++iz) {
    const double zc = -L + (static_cast<double>(iz) + 0.5) * cell;
    const double z2 = zc * zc + cell * cell / 12;
    const double expected = 0.5 * rho * a * (a + mu) * (z2 - L * L);
    std::printf("row z=%6.2f love_zz=%10.3f continuum=%10.3f\n", zc, s.love_zz_rows[iz], expected);
    if (std::fabs(zc) < 0.65 * L) {
      EXPECT_NEAR(s.love_zz_rows[iz], expected, 0.08 * std::fabs(expected)) << "row z = " << zc;
    }
  }
}

}  // namespace
}  // namespace rods
