// Closest points of two rod axes (segments): Ericson, Real-Time Collision Detection §5.1.9,
// written for segments given by centre, unit axis and half-length (MODEL.md §3).
//
// Segment A: P(s) = c_a + s u_a, s ∈ [−h_a, h_a]; segment B: Q(t) = c_b + t u_b, t ∈ [−h_b, h_b].
// With r = c_a − c_b, B = u_a·u_b, C = u_a·r, F = u_b·r the squared distance is
// |r|² + s² + t² + 2sC − 2tF − 2stB, stationary at s = tB − C, t = sB + F.
#pragma once

#include <algorithm>

#include "rods/vec2.hpp"

namespace rods {

struct Segment {
  Vec2 centre;
  Vec2 axis;   // unit vector
  double half_length = 0.0;  // h ≥ 0; h = 0 is a disk-like rod
};

struct ClosestPoints {
  double s = 0.0;   // axial coordinate of the closest point on A, from its centre
  double t = 0.0;   // axial coordinate of the closest point on B, from its centre
  Vec2 on_a;        // P(s)
  Vec2 on_b;        // Q(t)
  double distance2 = 0.0;
  bool parallel = false;  // the near-parallel branch was taken
};

// Axes closer to parallel than this (sin²φ below it) take the near-parallel branch, where the
// closest points are not unique. Why so small: for rods at a small angle φ the exact closest
// points sit at an end of the overlap, and the midpoint rule differs in distance by about
// φ·(overlap length)/2; with φ < 1e-12 that is < 1e-11 d, below check 1's 1e-10 tolerance and
// ~1e-8 of a typical overlap, while exactly parallel pairs (daughters, aligned rods) always take
// the branch. sin²φ is computed as (u_a×u_b)², which keeps full relative precision however
// small φ is (1 − (u_a·u_b)² would cancel to zero below φ ≈ 1e-8).
inline constexpr double kParallelSin2 = 1e-24;

inline double clamp_to(double v, double h) { return std::min(std::max(v, -h), h); }

inline ClosestPoints closest_points(const Segment& a, const Segment& b) {
  const Vec2 r = a.centre - b.centre;
  const double ha = a.half_length;
  const double hb = b.half_length;
  const double B = dot(a.axis, b.axis);
  const double C = dot(a.axis, r);
  const double F = dot(b.axis, r);
  ClosestPoints out;
  double s = 0.0;
  double t = 0.0;
  if (ha == 0.0 && hb == 0.0) {
    // two points
  } else if (ha == 0.0) {
    t = clamp_to(F, hb);
  } else if (hb == 0.0) {
    s = clamp_to(-C, ha);
  } else {
    const double sine = cross(a.axis, b.axis);
    const double denom = sine * sine;  // sin²φ
    if (denom > kParallelSin2) {
      s = clamp_to((B * F - C) / denom, ha);
      t = s * B + F;
      if (t < -hb) {
        t = -hb;
        s = clamp_to(t * B - C, ha);
      } else if (t > hb) {
        t = hb;
        s = clamp_to(t * B - C, ha);
      }
    } else {
      // Near-parallel: B's end points project onto A's axis at s = ±hb·B − C. Where the
      // projections overlap, take the midpoint of the overlap so side-by-side rods feel a
      // central force and no spurious torque (MODEL.md §3).
      out.parallel = true;
      const double s1 = -hb * B - C;
      const double s2 = hb * B - C;
      const double lo = std::max(-ha, std::min(s1, s2));
      const double hi = std::min(ha, std::max(s1, s2));
      if (lo <= hi) {
        s = 0.5 * (lo + hi);
        t = clamp_to(s * B + F, hb);
      } else {
        s = std::max(s1, s2) < -ha ? -ha : ha;
        t = clamp_to(s * B + F, hb);
        s = clamp_to(t * B - C, ha);
      }
    }
  }
  out.s = s;
  out.t = t;
  out.on_a = a.centre + s * a.axis;
  out.on_b = b.centre + t * b.axis;
  out.distance2 = norm2(out.on_a - out.on_b);
  return out;
}

}  // namespace rods
