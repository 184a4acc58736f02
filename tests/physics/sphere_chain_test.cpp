// The sphere_chain rod–rod contact of MODEL.md §3 (switch `contact_rule`): closed forms for
// side-by-side and end-to-end pairs, torques and virial against a brute-force sum over the
// sub-contacts, Newton's third law and angular momentum, and determinism (threads, SIMD,
// checkpoint and restart) of a channel run with it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "../support/test_world.hpp"
#include "rods/checkpoint.hpp"
#include "rods/simd.hpp"
#include "rods/sphere_chain.hpp"

namespace rods {
namespace {

constexpr double kSpacing = 0.25;  // the default contact_sphere_spacing [d]

Params chain_open_space() {
  Params p = testing::open_space(100, 100);
  p.mu = 0;
  p.sample_interval = 1.0;
  p.contact_rule = ContactRule::kSphereChain;
  return p;
}

// The hot copy of a rod as the engine builds it (line mass, caps included, growth velocity on).
ContactBody body_of(const Rod& r) {
  return {r.x, r.z, std::cos(r.theta), std::sin(r.theta), 0.5 * (r.length - 1.0),
          r.vx, r.vz, r.omega, r.growth_rate, r.length};
}

// One sub-contact as MODEL.md §3 defines it, written out here without the engine's geometry: its
// point c_k and its weighted force F_k on rod i.
struct SubContact {
  Vec2 point;
  Vec2 force_on_i;
};

std::vector<SubContact> brute_force_sub_contacts(const ContactBody& bi, const ContactBody& bj,
                                                 const ContactLaw& law, double spacing) {
  std::vector<SubContact> out;
  const double m_eff = bi.mass * bj.mass / (bi.mass + bj.mass);
  auto velocity = [](const ContactBody& b, Vec2 c, double s) {
    return Vec2{b.vx - b.omega * (c.z - b.z) + b.growth_rate * s * b.ux,
                b.vz + b.omega * (c.x - b.x) + b.growth_rate * s * b.uz};
  };
  auto one_way = [&](const ContactBody& own, const ContactBody& other, double sign) {
    const int n = std::max(1, static_cast<int>(std::ceil(2.0 * own.h / spacing)) + 1);
    for (int k = 0; k < n; ++k) {
      const double s = n == 1 ? 0.0 : -own.h + 2.0 * own.h * k / (n - 1);
      const Vec2 a{own.x + s * own.ux, own.z + s * own.uz};
      const double t = std::clamp((a.x - other.x) * other.ux + (a.z - other.z) * other.uz,
                                  -other.h, other.h);
      const Vec2 q{other.x + t * other.ux, other.z + t * other.uz};
      const double dist = std::hypot(a.x - q.x, a.z - q.z);
      if (dist >= 1.0) continue;
      const Vec2 n_k{(a.x - q.x) / dist, (a.z - q.z) / dist};
      const Vec2 c{0.5 * (a.x + q.x), 0.5 * (a.z + q.z)};
      const Vec2 v = velocity(own, c, s) - velocity(other, c, t);
      const double v_n = dot(v, n_k);
      const double delta = 1.0 - dist;
      const double f_n = normal_force(law, delta, v_n, m_eff);
      const Vec2 f = f_n * n_k + tangential_force(law, delta, v - v_n * n_k, m_eff, f_n);
      out.push_back({c, (0.5 * sign) * f});
    }
  };
  one_way(bi, bj, 1.0);
  one_way(bj, bi, -1.0);
  return out;
}

// Forces and torques of a two-rod world after World::evaluate_forces.
struct PairResult {
  Vec2 force_i, force_j;
  double torque_i, torque_j;
};

PairResult evaluate(const Params& p, const Rod& i, const Rod& j) {
  World w(p, testing::make_state({i, j}));
  w.evaluate_forces();
  const RodStore& r = w.state().rods;
  return {{r.fx[0], r.fz[0]}, {r.fx[1], r.fz[1]}, r.torque[0], r.torque[1]};
}

TEST(SphereChain, SpheresRunFromCapCentreToCapCentre) {
  EXPECT_EQ(chain_sphere_count(2.0, 0.25), 17);
  EXPECT_EQ(chain_sphere_count(2.0, 0.3), 15);  // ceil(13.3) + 1: spacing 4/14 < 0.3
  EXPECT_EQ(chain_sphere_count(0.0, 0.25), 1);  // a disk
  EXPECT_EQ(chain_sphere_position(0, 17, 2.0), -2.0);
  EXPECT_EQ(chain_sphere_position(16, 17, 2.0), 2.0);
  EXPECT_EQ(chain_sphere_position(8, 17, 2.0), 0.0);
  EXPECT_EQ(chain_sphere_position(0, 1, 0.0), 0.0);
}

TEST(SphereChain, ParallelSideBySidePairFeelsOneHertzForcePerSphereInTheOverlap) {
  // Two rods along x (h = 2), the second at z = 1 − δ. Centred, all 17 spheres of each rod see
  // the other axis straight across: 2 × 17 half contacts, F = 17 k_n δ^{3/2} and no torque.
  // Shifted by 1 along x, the overlap is 3 long and holds 13 spheres of each rod; the others
  // are at least one spacing past the other's cap, out of reach.
  const Params p = chain_open_space();
  for (double delta : {1e-4, 1e-3, 5e-3}) {
    SCOPED_TRACE(delta);
    const double hertz = p.k_n * std::pow(delta, 1.5);
    const Rod below = testing::make_rod(0, 0.0, 0.0, 0.0, 5.0);
    const PairResult centred = evaluate(p, below, testing::make_rod(1, 0.0, 1.0 - delta, 0.0, 5.0));
    EXPECT_NEAR(centred.force_j.z, 17 * hertz, 1e-9 * 17 * hertz);
    EXPECT_EQ(centred.force_j.x, 0.0);
    EXPECT_EQ(centred.force_i.z, -centred.force_j.z);
    EXPECT_NEAR(centred.torque_i, 0.0, 1e-12 * 17 * hertz);
    EXPECT_NEAR(centred.torque_j, 0.0, 1e-12 * 17 * hertz);
    const PairResult shifted = evaluate(p, below, testing::make_rod(1, 1.0, 1.0 - delta, 0.0, 5.0));
    EXPECT_NEAR(shifted.force_j.z, 13 * hertz, 1e-9 * 13 * hertz);
    // The force is spread evenly over x ∈ [−1, 2], centred at x = 0.5: half a unit right of
    // rod i's centre, where it pushes i down, and half a unit left of j's, where it pushes j up;
    // both turn clockwise with τ = −0.5 × 13 k_n δ^{3/2}.
    EXPECT_NEAR(shifted.torque_i, -0.5 * 13 * hertz, 1e-9 * 13 * hertz);
    EXPECT_NEAR(shifted.torque_j, -0.5 * 13 * hertz, 1e-9 * 13 * hertz);
  }
  // The same pair under closest_points: one central contact, k_n δ^{3/2}.
  Params one = p;
  one.contact_rule = ContactRule::kClosestPoints;
  const PairResult single = evaluate(one, testing::make_rod(0, 0, 0, 0, 5.0),
                                     testing::make_rod(1, 0, 1.0 - 1e-3, 0, 5.0));
  EXPECT_NEAR(single.force_j.z, p.k_n * std::pow(1e-3, 1.5), 1e-6);
}

TEST(SphereChain, SideBySidePairResistsRelativeRotationInProportionToTheTilt) {
  // Rod j beside rod i, turned by a small φ about its centre: the end that comes nearer presses
  // harder, and the torque on j turns it back, ∝ φ (a smooth torsional stiffness). Under
  // closest_points the single contact jumps to the nearer end, so its torque does not vanish
  // with φ.
  auto torque_on_j = [](ContactRule rule, double phi) {
    Params p = chain_open_space();
    p.contact_rule = rule;
    return evaluate(p, testing::make_rod(0, 0, 0, 0, 5.0),
                    testing::make_rod(1, 0, 1.0 - 1e-3, phi, 5.0)).torque_j;
  };
  const double small = torque_on_j(ContactRule::kSphereChain, 1e-5);
  const double twice = torque_on_j(ContactRule::kSphereChain, 2e-5);
  EXPECT_LT(small, 0.0);
  EXPECT_GT(torque_on_j(ContactRule::kSphereChain, -1e-5), 0.0);
  EXPECT_NEAR(twice / small, 2.0, 0.02);
  const double single_small = torque_on_j(ContactRule::kClosestPoints, 1e-5);
  const double single_twice = torque_on_j(ContactRule::kClosestPoints, 2e-5);
  EXPECT_LT(single_small, 0.0);
  EXPECT_NEAR(single_twice / single_small, 1.0, 0.05);  // (δ + 2hφ)^{3/2} grows by 3 %
}

TEST(SphereChain, EndToEndCollinearPairGetsTheClosestPointsContactBitForBit) {
  // One sphere touches each way, at the same two points: the halves add up to the closest
  // points contact, with damping, friction and the growth velocity all in play.
  ContactLaw law{2e6, 220.0, 220.0, 0.5, 0.5};
  for (double delta : {1e-4, 3e-3, 0.05}) {
    SCOPED_TRACE(delta);
    ContactBody left = body_of(testing::make_rod(0, -2.0, 0.0, 0.0, 3.0, 0.7));
    ContactBody right = body_of(testing::make_rod(1, 0.0, 0.0, 0.0, 4.0, 1.1));
    right.x = left.x + left.h + right.h + 1.0 - delta;
    left.vx = 0.4;
    left.vz = 0.3;
    right.omega = 0.2;
    const RodContact single = rod_contact(left, right, law);
    const ChainContact chain = sphere_chain_contact(left, right, law, kSpacing);
    ASSERT_TRUE(single.touching);
    EXPECT_TRUE(chain.contact.touching);
    EXPECT_EQ(chain.contact.overlap, single.overlap);
    EXPECT_EQ(chain.contact.point.x, single.point.x);
    EXPECT_EQ(chain.contact.point.z, single.point.z);
    EXPECT_EQ(chain.contact.force.x, single.force.x);
    EXPECT_EQ(chain.contact.force.z, single.force.z);
    EXPECT_EQ(chain.moment.xz - chain.moment.zx, 0.0);
    EXPECT_EQ(chain.moment.xx, 0.0);
  }
}

TEST(SphereChain, HeadOnCollisionOfCollinearRodsRunsAsUnderClosestPoints) {
  // Two growing rods along x meet head on and bounce: the whole trajectory, step by step, is the
  // closest_points one.
  auto run = [](ContactRule rule) {
    Params p = testing::open_space(100, 100);
    p.mu = 0.1;
    p.sample_interval = 0.01;
    p.contact_rule = rule;
    Rod left = testing::make_rod(0, -2.2, 0.0, 0.0, 3.0, 0.5);
    Rod right = testing::make_rod(1, 1.8, 0.0, 0.0, 4.0, 0.8);
    left.vx = 1.0;
    right.vx = -1.0;
    World w(p, testing::make_state({left, right}));
    w.run_until(0.6);
    EXPECT_LT(w.state().rods.vx[0], 0.0);  // they did bounce
    return w.state_hash();
  };
  EXPECT_EQ(hash_hex(run(ContactRule::kSphereChain)), hash_hex(run(ContactRule::kClosestPoints)));
}

// Two rods that touch at a slant, moving, growing and with friction at the Coulomb cap or
// below: several sub-contacts of different depths each way, none deeper than 0.1 d.
std::vector<std::pair<Rod, Rod>> tilted_pairs() {
  std::vector<std::pair<Rod, Rod>> out;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  while (out.size() < 40) {
    Rod i = testing::make_rod(0, 0.3 * unit(rng), 0.3 * unit(rng), M_PI * unit(rng),
                              3.0 + 2.0 * unit(rng), 0.5 + 0.4 * unit(rng));
    const double side = i.theta + M_PI / 2 + 0.3 * unit(rng);
    const double gap = 0.93 + 0.05 * unit(rng);
    Rod j = testing::make_rod(1, i.x + gap * std::cos(side) + 0.8 * unit(rng) * std::cos(i.theta),
                              i.z + gap * std::sin(side) + 0.8 * unit(rng) * std::sin(i.theta),
                              i.theta + 0.2 * unit(rng), 3.0 + 2.0 * unit(rng),
                              0.5 + 0.4 * unit(rng));
    i.vx = unit(rng); i.vz = unit(rng); i.omega = unit(rng);
    j.vx = unit(rng); j.vz = unit(rng); j.omega = unit(rng);
    const ContactLaw law{2e6, 220, 220, 0.3, 0.5};
    if (brute_force_sub_contacts(body_of(i), body_of(j), law, kSpacing).size() >= 3 &&
        sphere_chain_contact(body_of(i), body_of(j), law, kSpacing).contact.overlap < 0.1) {
      out.emplace_back(i, j);
    }
  }
  return out;
}

TEST(SphereChain, TiltedPairForcesAndTorquesAreTheSumOverSubContacts) {
  Params p = chain_open_space();
  p.nu_cc = 0.3;
  const ContactLaw law{p.k_n, p.gamma_n, p.gamma_t, p.nu_cc, p.alpha};
  for (const auto& [i, j] : tilted_pairs()) {
    Vec2 force;
    double torque_i = 0.0, torque_j = 0.0;
    for (const SubContact& c : brute_force_sub_contacts(body_of(i), body_of(j), law, kSpacing)) {
      force = force + c.force_on_i;
      torque_i += cross(c.point - Vec2{i.x, i.z}, c.force_on_i);
      torque_j += cross(c.point - Vec2{j.x, j.z}, -c.force_on_i);
    }
    const double scale = std::sqrt(norm2(force)) * (i.length + j.length);
    const PairResult got = evaluate(p, i, j);
    EXPECT_NEAR(got.force_i.x, force.x, 1e-10 * scale);
    EXPECT_NEAR(got.force_i.z, force.z, 1e-10 * scale);
    EXPECT_NEAR(got.torque_i, torque_i, 1e-10 * scale);
    EXPECT_NEAR(got.torque_j, torque_j, 1e-10 * scale);
  }
}

TEST(SphereChain, TiltedPairVirialIsTheSumOverSubContacts) {
  // MODEL.md §8: each rod's virial Σ_k (c_k − r)⊗F_k, as the engine records it on a sampling
  // step. Velocity-free forces (no damping, friction or growth), so the brute force needs only
  // the positions after the step.
  Params p = chain_open_space();
  p.gamma_n = 0.0;
  p.sample_interval = p.dt;
  const ContactLaw law{p.k_n, 0.0, p.gamma_t, 0.0, p.alpha};
  for (auto [i, j] : tilted_pairs()) {
    i.growth_rate = j.growth_rate = 0.0;
    World w(p, testing::make_state({i, j}));
    w.step();
    ASSERT_TRUE(w.sampled_last_step());
    const RodStore& r = w.state().rods;
    const Rod now_i = r.get(0), now_j = r.get(1);
    double expect[2][4] = {};
    for (const SubContact& c : brute_force_sub_contacts(body_of(now_i), body_of(now_j), law, kSpacing)) {
      for (int rod = 0; rod < 2; ++rod) {
        const Rod& own = rod == 0 ? now_i : now_j;
        const Vec2 arm = c.point - Vec2{own.x, own.z};
        const Vec2 f = rod == 0 ? c.force_on_i : -c.force_on_i;
        expect[rod][0] += arm.x * f.x;
        expect[rod][1] += arm.x * f.z;
        expect[rod][2] += arm.z * f.x;
        expect[rod][3] += arm.z * f.z;
      }
    }
    const RodVirial v = w.rod_virial();
    ASSERT_EQ(v.xx.size(), 2u);
    const double scale = std::sqrt(r.fx[0] * r.fx[0] + r.fz[0] * r.fz[0]) * (i.length + j.length);
    for (std::size_t rod = 0; rod < 2; ++rod) {
      EXPECT_NEAR(v.xx[rod], expect[rod][0], 1e-10 * scale);
      EXPECT_NEAR(v.xz[rod], expect[rod][1], 1e-10 * scale);
      EXPECT_NEAR(v.zx[rod], expect[rod][2], 1e-10 * scale);
      EXPECT_NEAR(v.zz[rod], expect[rod][3], 1e-10 * scale);
    }
  }
}

TEST(SphereChain, PairForcesObeyNewtonsThirdLawAndConserveAngularMomentum) {
  // F_i = −F_j exactly; τ_i + τ_j + (r_i − O)×F_i + (r_j − O)×F_j = 0 to round-off about any O.
  Params p = chain_open_space();
  p.nu_cc = 0.3;
  const std::vector<Vec2> origins{{0, 0}, {7.5, -3.0}, {-40.0, 25.0}};
  for (const auto& [i, j] : tilted_pairs()) {
    const PairResult got = evaluate(p, i, j);
    ASSERT_GT(norm2(got.force_i), 0.0);
    EXPECT_EQ(got.force_i.x, -got.force_j.x);
    EXPECT_EQ(got.force_i.z, -got.force_j.z);
    for (const Vec2 o : origins) {
      const double total = got.torque_i + got.torque_j + cross(Vec2{i.x, i.z} - o, got.force_i) +
                           cross(Vec2{j.x, j.z} - o, got.force_j);
      const double scale = std::sqrt(norm2(got.force_i)) * (i.length + j.length + std::sqrt(norm2(o)));
      EXPECT_NEAR(total, 0.0, 1e-12 * scale);
    }
  }
}

// ---- Determinism of a channel run with the sphere chain --------------------------------------

// The 20 × 20 channel under sphere_chain: it fills by t ≈ 3, then rods divide and leave.
Params chain_channel(std::int64_t threads) {
  Params p = testing::small_channel();
  p.contact_rule = ContactRule::kSphereChain;
  p.threads = threads;
  return p;
}

std::uint64_t chain_run_hash(std::int64_t threads) {
  World w(chain_channel(threads));
  w.run_until(5.0);
  EXPECT_GT(w.state().divisions, 20);
  EXPECT_GT(w.state().exits_low + w.state().exits_high, 0);
  return w.state_hash();
}

TEST(SphereChainDeterminism, SameStateHashForOneAndTwoThreadsWithSimdOffAndOn) {
  const SimdLevel chosen = simd_level();
  set_simd(SimdLevel::kScalar);
  const std::uint64_t one_scalar = chain_run_hash(1);
  set_simd(resolve_simd("auto"));
  EXPECT_EQ(hash_hex(chain_run_hash(1)), hash_hex(one_scalar)) << "1 thread, SIMD";
  EXPECT_EQ(hash_hex(chain_run_hash(2)), hash_hex(one_scalar)) << "2 threads, SIMD";
  set_simd(SimdLevel::kScalar);
  EXPECT_EQ(hash_hex(chain_run_hash(2)), hash_hex(one_scalar)) << "2 threads, scalar";
  set_simd(chosen);
  // And the rule is in effect: closest_points runs another trajectory.
  Params other = chain_channel(1);
  other.contact_rule = ContactRule::kClosestPoints;
  World w(other);
  w.run_until(5.0);
  EXPECT_NE(w.state_hash(), one_scalar);
}

TEST(SphereChainDeterminism, SplitRunThroughACheckpointMatchesTheStraightRun) {
  World straight(chain_channel(1));
  straight.run_until(3.0);
  const std::string bytes = checkpoint_bytes(make_checkpoint(straight));
  straight.run_until(5.0);
  Checkpoint loaded = checkpoint_from_bytes(bytes, "memory");
  EXPECT_EQ(loaded.params.contact_rule, ContactRule::kSphereChain);
  loaded.params.threads = 2;
  World second(loaded.params, std::move(loaded.state));
  second.run_until(5.0);
  EXPECT_EQ(hash_hex(second.state_hash()), hash_hex(straight.state_hash()));
  EXPECT_EQ(second.state().step, straight.state().step);
}

}  // namespace
}  // namespace rods
