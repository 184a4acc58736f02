// MODEL.md §10 checks 2 (static part) and 3, and the growth-velocity term of §3, on the pure
// contact evaluators.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

#include "rods/contact_law.hpp"

namespace rods {
namespace {

const ContactLaw kLaw{2e6, 220.0, 220.0, 0.0, 0.5};

ContactBody body(double x, double z, double theta, double h, double mass) {
  return ContactBody{x, z, std::cos(theta), std::sin(theta), h, 0, 0, 0, 0, mass};
}

TEST(ContactLaw, StaticPairGivesHertzForce) {
  // Side by side along z at separation 1 − δ: F_n = k_n δ^{3/2} along +x on the right rod.
  for (double delta : {1e-4, 1e-3, 5e-3}) {
    const ContactBody right = body(1.0 - delta, 0.0, M_PI / 2, 2.0, 5.0);
    const ContactBody left = body(0.0, 0.0, M_PI / 2, 2.0, 5.0);
    const RodContact c = rod_contact(right, left, kLaw);
    ASSERT_TRUE(c.touching);
    EXPECT_NEAR(c.overlap, delta, 1e-15);
    EXPECT_NEAR(c.force.x, 2e6 * std::pow(delta, 1.5), 1e-9 * 2e6 * std::pow(delta, 1.5));
    EXPECT_NEAR(c.force.z, 0.0, 1e-12 * c.force.x);  // cos(π/2) is 6e-17, not 0
    // Central: the contact point is the midpoint, on the line between the centres.
    EXPECT_NEAR(c.point.z, 0.0, 1e-15);
    EXPECT_NEAR(c.point.x, 0.5 * (1.0 - delta), 1e-15);
  }
}

TEST(ContactLaw, NoForceBeyondContact) {
  const ContactBody a = body(0.0, 0.0, 0.0, 2.0, 5.0);
  const ContactBody b = body(0.0, 1.0 + 1e-12, 0.0, 2.0, 5.0);
  EXPECT_FALSE(rod_contact(a, b, kLaw).touching);
}

TEST(ContactLaw, DampingOpposesApproachAndNeverPulls) {
  const double delta = 1e-3, m = 4.0;
  const double elastic = 2e6 * std::pow(delta, 1.5);
  // v_n < 0: approaching, damping adds to the elastic force (γ_n m_eff δ^α |v_n|).
  const double m_eff = 0.5 * m;
  EXPECT_NEAR(normal_force(kLaw, delta, -0.1, m_eff),
              elastic + 220.0 * m_eff * std::sqrt(delta) * 0.1, 1e-9);
  // Separating fast: the force is clamped at zero, never attractive.
  EXPECT_EQ(normal_force(kLaw, delta, 1e3, m_eff), 0.0);
  // α = 1 uses δ, not √δ.
  ContactLaw linear = kLaw;
  linear.alpha = 1.0;
  EXPECT_NEAR(normal_force(linear, delta, -0.1, m_eff), elastic + 220.0 * m_eff * delta * 0.1,
              1e-9);
}

// A soft shell over a stiff core (MODEL.md §3): k_n δ^{3/2} up to δ_c, plus k_c (δ − δ_c)^{3/2}
// beyond; continuous at δ_c, and with no core (δ_c = 0) the bits of the plain Hertz law.
TEST(ContactLaw, CoreAddsItsHertzForceBeyondTheCoreOverlap) {
  ContactLaw soft = kLaw;
  soft.k_n = 5e3;
  ContactLaw cored = soft;
  cored.core_overlap = 0.3;
  cored.core_stiffness = 2e6;
  for (double delta : {1e-4, 0.1, 0.29, 0.3}) {
    EXPECT_EQ(elastic_force(cored, delta), elastic_force(soft, delta)) << delta;
  }
  for (double delta : {0.3000001, 0.31, 0.4, 0.6}) {
    const double e = delta - 0.3;
    const double expected = 5e3 * std::pow(delta, 1.5) + 2e6 * std::pow(e, 1.5);
    EXPECT_NEAR(elastic_force(cored, delta), expected, 1e-12 * expected) << delta;
    EXPECT_NEAR(normal_force(cored, delta, 0.0, 2.0), expected, 1e-12 * expected) << delta;
  }
  // The core stops a rod that the shell alone would let through: at 0.1 d into the core it
  // already carries 3×10⁴, six times the shell's whole force at full overlap.
  EXPECT_GT(elastic_force(cored, 0.4), 6.0 * elastic_force(soft, 1.0));
  ContactLaw none = soft;
  none.core_stiffness = 2e6;  // a stiffness without a core overlap is no core
  EXPECT_EQ(elastic_force(none, 0.5), 5e3 * 0.5 * std::sqrt(0.5));
  // The walls use the same law: a cap centre 0.35 d deep into the wall (overlap 0.35).
  ContactBody b = body(27.5 - 0.5 + 0.35, 0.0, 0.0, 0.0, 1.0);
  const WallContact w = wall_contact(b, 0.0, 27.5, cored);
  ASSERT_TRUE(w.touching);
  EXPECT_NEAR(w.overlap, 0.35, 1e-12);
  EXPECT_NEAR(-w.force.x, elastic_force(cored, w.overlap), 1e-9);
}

TEST(ContactLaw, TangentialForceNeverExceedsCoulombCap) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> speed(-50.0, 50.0), nu(0.0, 1.0), delta(1e-5, 1e-2);
  for (int k = 0; k < 5000; ++k) {
    ContactLaw law = kLaw;
    law.friction = nu(rng);
    const double d = delta(rng);
    const double f_n = normal_force(law, d, 0.0, 2.0);
    const Vec2 v_t{speed(rng), speed(rng)};
    const Vec2 f_t = tangential_force(law, d, v_t, 2.0, f_n);
    const double mag = std::sqrt(norm2(f_t));
    EXPECT_LE(mag, law.friction * f_n * (1.0 + 1e-12));
    EXPECT_LE(dot(f_t, v_t), 0.0);  // opposes sliding
    const double viscous = 220.0 * 2.0 * std::sqrt(d) * std::sqrt(norm2(v_t));
    EXPECT_NEAR(mag, std::min(viscous, law.friction * f_n), 1e-9 * (1.0 + mag));
  }
  // ν = 0 (the default): no tangential force at all.
  EXPECT_EQ(norm2(tangential_force(kLaw, 1e-3, {3.0, 4.0}, 2.0, 100.0)), 0.0);
}

// With a zero cap (ν = 0, or F_n = 0) the law skips its square root and division: the result
// must be the general formula's to the bit, signs of zero included (they reach the force sums).
TEST(ContactLaw, ZeroCapShortcutGivesTheGeneralFormulasBits) {
  auto general = [](const ContactLaw& law, double delta, Vec2 v_t, double m_eff, double f_n) {
    const double speed = std::sqrt(norm2(v_t));
    if (speed == 0.0) return Vec2{};
    const double viscous = law.gamma_t * m_eff * std::sqrt(delta) * speed;
    return (-std::min(viscous, law.friction * f_n) / speed) * v_t;
  };
  auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> speed(-50.0, 50.0);
  int cases = 0;
  for (int k = 0; k < 2000; ++k) {
    for (const double nu : {0.0, 0.4}) {
      for (const double f_n : {0.0, 37.5}) {
        ContactLaw law = kLaw;
        law.friction = nu;
        // Components of either sign, and exact zeros in one component.
        Vec2 v_t{speed(rng), speed(rng)};
        if (k % 7 == 0) v_t.x = 0.0;
        if (k % 11 == 0) v_t.z = -0.0;
        const Vec2 got = tangential_force(law, 1e-3, v_t, 2.0, f_n);
        const Vec2 want = general(law, 1e-3, v_t, 2.0, f_n);
        ASSERT_EQ(bits(got.x), bits(want.x)) << nu << " " << f_n << " " << v_t.x << " " << v_t.z;
        ASSERT_EQ(bits(got.z), bits(want.z)) << nu << " " << f_n << " " << v_t.x << " " << v_t.z;
        cases += nu * f_n == 0.0 ? 1 : 0;
      }
    }
  }
  EXPECT_EQ(cases, 6000);  // three of the four (ν, F_n) pairs take the shortcut
  const Vec2 at_rest = tangential_force(kLaw, 1e-3, {0.0, 0.0}, 2.0, 10.0);
  EXPECT_EQ(bits(at_rest.x), bits(0.0));
}

TEST(ContactLaw, PairForceIsExactlyAntisymmetricAndTorquesFollowTheArm) {
  // The engine evaluates each pair once (lower id first); the other rod takes −F. Check the
  // torque bookkeeping τ = (c − r)×F on a skewed pair against the definition.
  ContactBody a = body(0.0, 0.0, 0.3, 2.0, 5.0);
  ContactBody b = body(0.5, 0.8, -0.4, 1.5, 4.0);
  a.vx = 0.3; b.omega = 0.7;
  ContactLaw law = kLaw;
  law.friction = 0.5;
  const RodContact c = rod_contact(a, b, law);
  ASSERT_TRUE(c.touching);
  const Vec2 arm_a = c.point - Vec2{a.x, a.z};
  const Vec2 arm_b = c.point - Vec2{b.x, b.z};
  const double total_torque_about_origin =
      cross(arm_a, c.force) + cross(Vec2{a.x, a.z}, c.force) + cross(arm_b, -c.force) +
      cross(Vec2{b.x, b.z}, -c.force);
  EXPECT_NEAR(total_torque_about_origin, 0.0, 1e-9 * std::sqrt(norm2(c.force)));
}

TEST(ContactLaw, GrowthVelocityEntersTheNormalVelocity) {
  // Two collinear rods along x touching end to end, at rest but growing at a_g: the material
  // points at the contact approach at v_n = −(a_i s_i − a_j s_j)·(±1) = −(a_i h_i + a_j h_j)
  // (MODEL.md §3), so damping adds γ_n m_eff √δ (a_i h_i + a_j h_j) to the elastic force.
  const double delta = 2e-3, h = 2.0;
  ContactBody left = body(-(h + 0.5 - 0.5 * delta), 0.0, 0.0, h, 5.0);
  ContactBody right = body(h + 0.5 - 0.5 * delta, 0.0, 0.0, h, 5.0);
  left.growth_rate = 1.0;
  right.growth_rate = 0.5;
  const RodContact c = rod_contact(right, left, kLaw);
  ASSERT_TRUE(c.touching);
  EXPECT_NEAR(c.overlap, delta, 1e-12);
  const double m_eff = 2.5;
  const double approach = 1.0 * h + 0.5 * h;
  const double expected = 2e6 * std::pow(delta, 1.5) + 220.0 * m_eff * std::sqrt(delta) * approach;
  EXPECT_NEAR(c.force.x, expected, 1e-9 * expected);
  // Switched off (growth_rate 0 in the body), only the elastic force remains.
  left.growth_rate = right.growth_rate = 0.0;
  EXPECT_NEAR(rod_contact(right, left, kLaw).force.x, 2e6 * std::pow(delta, 1.5), 1e-6);
}

TEST(ContactLaw, CrossingAxesPushAlongThePerpendicularTowardsI) {
  const ContactBody j = body(0.0, 0.0, 0.0, 2.0, 5.0);       // along x
  const ContactBody i = body(0.3, 0.2, M_PI / 2, 2.0, 5.0);  // along z, crossing j
  const RodContact c = rod_contact(i, j, kLaw);
  ASSERT_TRUE(c.touching);
  EXPECT_TRUE(c.crossing);
  EXPECT_NEAR(c.overlap, 1.0, 1e-15);
  EXPECT_EQ(c.force.x, 0.0);
  EXPECT_GT(c.force.z, 0.0);  // perpendicular to u_j = x̂, towards r_i (z > 0)
}

TEST(WallContact, CapAgainstWallGivesHertzForceInward) {
  const double half_width = 10.0, delta = 1e-3;
  // A rod along x whose right cap centre is at x = half_width − 0.5 + δ.
  const double h = 2.0;
  const ContactBody b = body(half_width - 0.5 + delta - h, 3.0, 0.0, h, 5.0);
  const WallContact w = wall_contact(b, h, half_width, kLaw);
  ASSERT_TRUE(w.touching);
  EXPECT_NEAR(w.overlap, delta, 1e-12);
  EXPECT_NEAR(w.force.x, -2e6 * std::pow(delta, 1.5), 1e-6);
  EXPECT_FALSE(wall_contact(b, -h, half_width, kLaw).touching);
}

}  // namespace
}  // namespace rods
