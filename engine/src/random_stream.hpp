// Counter-based random numbers (Random123 Philox4x32-10) keyed by (seed, rod id, purpose), so a
// draw never depends on thread count, storage order or restarts, and there is nothing to
// checkpoint (MODEL.md §2; the scheme HOOMD-blue uses, keyed by particle).
#pragma once

#include <Random123/philox.h>

#include <cmath>
#include <cstdint>
#include <numbers>

namespace rods {

enum class RandomPurpose : std::uint32_t {
  kGrowthRate = 1,
  kDivisionLength = 2,
  kDivisionKick = 3,
  kPlacement = 4,
  kDivisionSpin = 5,
};

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::int64_t rod_id, RandomPurpose purpose) {
    const auto id = static_cast<std::uint64_t>(rod_id);
    counter_ = {{static_cast<std::uint32_t>(id), static_cast<std::uint32_t>(id >> 32),
                 static_cast<std::uint32_t>(purpose), 0u}};
    key_ = {{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)}};
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() {
    if (cached_ == 0) refill();
    const std::uint32_t hi = block_[4 - cached_];
    const std::uint32_t lo = block_[5 - cached_];
    cached_ -= 2;
    const std::uint64_t bits = ((static_cast<std::uint64_t>(hi) << 32) | lo) >> 11;
    return static_cast<double>(bits) * 0x1.0p-53;
  }

  // Standard normal by Box–Muller (the cosine branch only, so each normal uses two uniforms).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  void refill() {
    const r123::Philox4x32::ctr_type out = generator_(counter_, key_);
    for (int k = 0; k < 4; ++k) block_[k] = out.v[k];
    counter_.v[3] += 1;
    cached_ = 4;
  }

  r123::Philox4x32 generator_;
  r123::Philox4x32::ctr_type counter_;
  r123::Philox4x32::key_type key_;
  std::uint32_t block_[4] = {0, 0, 0, 0};
  int cached_ = 0;
};

}  // namespace rods
