// MODEL.md §10 check 1: closest points agree with brute force for random, parallel, collinear
// and crossing segments.
#include <gtest/gtest.h>

#include <random>

#include "rods/contact_geometry.hpp"

namespace rods {
namespace {

// Brute force: the squared distance is convex in (s, t), so a coarse grid followed by nested
// golden-section searches converges to the exact minimum (to ~1e-15 here).
double brute_force_distance(const Segment& a, const Segment& b) {
  auto point = [](const Segment& g, double s) { return g.centre + s * g.axis; };
  auto min_over_t = [&](double s) {
    const Vec2 p = point(a, s);
    double lo = -b.half_length, hi = b.half_length;
    for (int k = 0; k < 200 && hi - lo > 1e-14; ++k) {
      const double m1 = lo + (hi - lo) * 0.381966011250105;
      const double m2 = hi - (hi - lo) * 0.381966011250105;
      if (norm2(p - point(b, m1)) < norm2(p - point(b, m2))) hi = m2; else lo = m1;
    }
    return norm2(p - point(b, 0.5 * (lo + hi)));
  };
  double lo = -a.half_length, hi = a.half_length;
  for (int k = 0; k < 200 && hi - lo > 1e-14; ++k) {
    const double m1 = lo + (hi - lo) * 0.381966011250105;
    const double m2 = hi - (hi - lo) * 0.381966011250105;
    if (min_over_t(m1) < min_over_t(m2)) hi = m2; else lo = m1;
  }
  return std::sqrt(min_over_t(0.5 * (lo + hi)));
}

void expect_consistent(const Segment& a, const Segment& b, const ClosestPoints& cp) {
  EXPECT_LE(std::fabs(cp.s), a.half_length + 1e-15);
  EXPECT_LE(std::fabs(cp.t), b.half_length + 1e-15);
  const Vec2 pa = a.centre + cp.s * a.axis;
  const Vec2 pb = b.centre + cp.t * b.axis;
  EXPECT_NEAR(norm2(pa - pb), cp.distance2, 1e-12);
  EXPECT_NEAR(std::sqrt(cp.distance2), brute_force_distance(a, b), 1e-10);
}

Segment random_segment(std::mt19937_64& rng, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread), angle(-M_PI, M_PI), h(0.0, 4.0);
  const double th = angle(rng);
  return {{u(rng), u(rng)}, {std::cos(th), std::sin(th)}, h(rng)};
}

TEST(ClosestPoints, RandomSegmentsMatchBruteForce) {
  std::mt19937_64 rng(12345);
  for (int k = 0; k < 2000; ++k) {
    const Segment a = random_segment(rng, 4.0);
    const Segment b = random_segment(rng, 4.0);
    expect_consistent(a, b, closest_points(a, b));
  }
}

TEST(ClosestPoints, ParallelSideBySideUseMidpointOfOverlap) {
  // Two parallel rods along z, offset in x by 0.9 and in z by 1: overlap of projections is
  // s ∈ [−2, 3] on A's axis, midpoint s = 0.5 → a central force (MODEL.md §3).
  const Segment a{{0.0, 0.0}, {0.0, 1.0}, 3.0};
  const Segment b{{0.9, 1.0}, {0.0, 1.0}, 3.0};
  const ClosestPoints cp = closest_points(a, b);
  EXPECT_TRUE(cp.parallel);
  EXPECT_NEAR(cp.s, 0.5, 1e-15);
  EXPECT_NEAR(cp.t, -0.5, 1e-15);
  EXPECT_NEAR(std::sqrt(cp.distance2), 0.9, 1e-15);
  // Anti-parallel axes give the same points.
  const Segment b_flipped{{0.9, 1.0}, {0.0, -1.0}, 3.0};
  const ClosestPoints cq = closest_points(a, b_flipped);
  EXPECT_NEAR(cq.s, 0.5, 1e-15);
  EXPECT_NEAR(cq.t, 0.5, 1e-15);
  expect_consistent(a, b_flipped, cq);
}

TEST(ClosestPoints, ParallelAndNearParallelMatchBruteForce) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0), tiny(-1e-7, 1e-7);
  for (int k = 0; k < 500; ++k) {
    const double th = u(rng);
    const Segment a{{u(rng), u(rng)}, {std::cos(th), std::sin(th)}, 2.5};
    const double tb = th + (k % 2 == 0 ? 0.0 : tiny(rng)) + (k % 3 == 0 ? M_PI : 0.0);
    const Segment b{{u(rng), u(rng)}, {std::cos(tb), std::sin(tb)}, 1.5};
    expect_consistent(a, b, closest_points(a, b));
  }
}

TEST(ClosestPoints, CollinearEndToEndAndOverlapping) {
  const Segment a{{0.0, 0.0}, {1.0, 0.0}, 2.0};
  const Segment b{{5.0, 0.0}, {1.0, 0.0}, 2.0};  // gap of 1 between tips of the axes
  ClosestPoints cp = closest_points(a, b);
  EXPECT_NEAR(cp.s, 2.0, 1e-15);
  EXPECT_NEAR(cp.t, -2.0, 1e-15);
  EXPECT_NEAR(cp.distance2, 1.0, 1e-15);
  const Segment c{{1.0, 0.0}, {-1.0, 0.0}, 2.0};  // overlapping collinear
  cp = closest_points(a, c);
  EXPECT_NEAR(cp.distance2, 0.0, 1e-15);
  expect_consistent(a, c, cp);
}

TEST(ClosestPoints, CrossingAxesHaveZeroDistance) {
  const Segment a{{0.0, 0.0}, {1.0, 0.0}, 2.0};
  const Segment b{{0.5, 0.3}, {0.0, 1.0}, 1.0};
  const ClosestPoints cp = closest_points(a, b);
  EXPECT_NEAR(cp.distance2, 0.0, 1e-30);
  EXPECT_NEAR(cp.s, 0.5, 1e-15);
  EXPECT_NEAR(cp.t, -0.3, 1e-15);
}

TEST(ClosestPoints, DegenerateSegmentsArePoints) {
  const Segment p{{1.0, 1.0}, {1.0, 0.0}, 0.0};
  const Segment q{{4.0, 5.0}, {0.0, 1.0}, 0.0};
  EXPECT_NEAR(closest_points(p, q).distance2, 25.0, 1e-12);
  const Segment line{{0.0, 0.0}, {0.0, 1.0}, 3.0};
  const ClosestPoints cp = closest_points(p, line);  // point beside a segment
  EXPECT_NEAR(cp.t, 1.0, 1e-15);
  EXPECT_NEAR(cp.distance2, 1.0, 1e-15);
  const ClosestPoints cr = closest_points(line, q);
  EXPECT_NEAR(cr.s, 3.0, 1e-15);
  expect_consistent(line, q, cr);
}

TEST(ClosestPoints, SymmetricUnderSwap) {
  std::mt19937_64 rng(99);
  for (int k = 0; k < 500; ++k) {
    const Segment a = random_segment(rng, 3.0);
    const Segment b = random_segment(rng, 3.0);
    EXPECT_NEAR(closest_points(a, b).distance2, closest_points(b, a).distance2, 1e-12);
  }
}

}  // namespace
}  // namespace rods
