// Hot copies (ContactBody) of rods at random centres, angles and half lengths, for the tests of
// the neighbour search.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "rods/contact_law.hpp"

namespace rods::testing {

// n bodies with centres uniform in [−half_width, half_width] × [−half_length, half_length],
// any angle, half lengths in [0, 3.5), at rest, unit mass.
inline std::vector<ContactBody> random_bodies(std::mt19937_64& rng, int n, double half_width,
                                              double half_length) {
  std::uniform_real_distribution<double> x(-half_width, half_width), z(-half_length, half_length),
      angle(-M_PI, M_PI), h(0.0, 3.5);
  std::vector<ContactBody> out;
  for (int k = 0; k < n; ++k) {
    const double th = angle(rng);
    const double cx = x(rng);
    const double cz = z(rng);
    out.push_back({cx, cz, std::cos(th), std::sin(th), h(rng), 0, 0, 0, 0, 1});
  }
  return out;
}

// The same with every axis within max_tilt of the z axis (either direction), as in the aligned
// channel, where the neighbour grid's cells are narrow across the rods.
inline std::vector<ContactBody> aligned_bodies(std::mt19937_64& rng, int n, double half_width,
                                               double half_length, double max_tilt) {
  std::uniform_real_distribution<double> tilt(-max_tilt, max_tilt);
  std::bernoulli_distribution flip(0.5);
  std::vector<ContactBody> out = random_bodies(rng, n, half_width, half_length);
  for (ContactBody& b : out) {
    const double th = 0.5 * M_PI + tilt(rng) + (flip(rng) ? M_PI : 0.0);
    b.ux = std::cos(th);
    b.uz = std::sin(th);
  }
  return out;
}

}  // namespace rods::testing
