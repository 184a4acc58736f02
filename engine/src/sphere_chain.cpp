#include "rods/sphere_chain.hpp"

#include <algorithm>
#include <cmath>

namespace rods {
namespace {

// Each sphere–axis contact is evaluated from both rods' spheres, so each counts half: the pair
// force is symmetric in i and j, and an end-to-end pair (one sphere touching each way, at the
// same two points) gets exactly the closest_points force (MODEL.md §3).
constexpr double kWeight = 0.5;

// A sphere of `own` at axial coordinate s against the axis segment of `other`, as the closest
// points of a point and a segment: s on own, t the clamped projection on other.
ClosestPoints sphere_and_axis(const ContactBody& own, double s, const ContactBody& other) {
  const Vec2 r_other{other.x, other.z};
  const Vec2 u_other{other.ux, other.uz};
  ClosestPoints cp;
  cp.s = s;
  cp.on_a = Vec2{own.x, own.z} + s * Vec2{own.ux, own.uz};
  cp.t = clamp_to(dot(u_other, cp.on_a - r_other), other.h);
  cp.on_b = r_other + cp.t * u_other;
  cp.distance2 = norm2(cp.on_a - cp.on_b);
  return cp;
}

}  // namespace

std::int64_t chain_sphere_count(double h, double spacing) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(2.0 * h / spacing)) + 1);
}

double chain_sphere_position(std::int64_t k, std::int64_t n, double h) {
  if (n == 1) return 0.0;
  return h * (static_cast<double>(2 * k) / static_cast<double>(n - 1) - 1.0);
}

ChainContact sphere_chain_contact(const ContactBody& bi, const ContactBody& bj,
                                  const ClosestPoints& cp, const ContactLaw& law, double spacing) {
  ChainContact out;
  constexpr double d = 1.0;
  if (!(cp.distance2 < d * d)) return out;
  RodContact& total = out.contact;
  ContactMoment& m = out.moment;
  total.point = 0.5 * (cp.on_a + cp.on_b);
  total.crossing = !(std::sqrt(cp.distance2) > kCrossingDistance);
  // weight: +1/2 for a sub-contact whose force is on i, −1/2 for one whose force is on j.
  auto add = [&](const RodContact& sub, double weight) {
    if (!sub.touching) return;
    const Vec2 f = weight * sub.force;
    const Vec2 arm = sub.point - total.point;
    total.touching = true;
    total.overlap = std::max(total.overlap, sub.overlap);
    total.force = total.force + f;
    m.xx += arm.x * f.x;
    m.xz += arm.x * f.z;
    m.zx += arm.z * f.x;
    m.zz += arm.z * f.z;
  };
  const std::int64_t n_i = chain_sphere_count(bi.h, spacing);
  for (std::int64_t k = 0; k < n_i; ++k) {
    const double s = chain_sphere_position(k, n_i, bi.h);
    add(contact_at(bi, bj, sphere_and_axis(bi, s, bj), law), kWeight);
  }
  const std::int64_t n_j = chain_sphere_count(bj.h, spacing);
  for (std::int64_t k = 0; k < n_j; ++k) {
    const double s = chain_sphere_position(k, n_j, bj.h);
    add(contact_at(bj, bi, sphere_and_axis(bj, s, bi), law), -kWeight);
  }
  return out;
}

}  // namespace rods
