// The browser view's frame: one binary WebSocket message per picture of the colony, compact so
// that 50 000 rods at 10 frames per second stay well inside a loopback or LAN link (9 bytes a
// rod: 450 kB per frame), decoded by server/web/view.js:
//
//   u32  header length H (little-endian)
//   H    bytes of JSON: step, time, n, Lx, Lz, caps, the quantisation ranges (z_min, z_max,
//        l_max, v_max, p_max), mu, and the latest observables sample (Q, sigma_xx, sigma_zz,
//        n_columns at its own step and time)
//   pad  zero bytes up to a multiple of 4
//   n ×  9 bytes per rod, in id order: u16 x, u16 z, u16 θ (little-endian), u8 length,
//        u8 speed, u8 pressure
//
// x is quantised over [−Lx/2, Lx/2], z over [z_min, z_max], θ mod π over [0, π) (the rod has no
// head), length over [0, l_max], speed |v| over [0, v_max]; pressure over [0, p_max] into
// 1..255, with 0 for a rod born since the last sample (its pressure is not known yet).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rods/world.hpp"

namespace rods::server {

inline constexpr std::size_t kRodBytes = 9;

// Each rod's contact pressure −(W_xx + W_zz)/2 from its virial W at one sampling step, by id.
struct PressureSample {
  std::vector<std::int64_t> ids;  // ascending, as the rod store
  std::vector<float> pressure;    // [mass d²/time²]
};

// What a frame shows, copied from the World on the simulation thread (plain column copies,
// the least it can do there); encode_frame then runs on the io thread.
struct FrameSource {
  std::int64_t step = 0;
  double time = 0.0;
  double Lx = 0.0, Lz = 0.0, mu = 0.0;
  bool caps = true;
  std::int64_t sample_step = 0;
  double sample_time = 0.0, sample_mu = 0.0, Q = 0.0, sigma_xx = 0.0, sigma_zz = 0.0, n_columns = 0.0;
  std::vector<std::int64_t> id;                 // the rod columns, in id order
  std::vector<double> x, z, theta, length, vx, vz;
  std::shared_ptr<const PressureSample> pressures;  // of the latest sample; null before one
  std::vector<std::size_t> rows;                // scratch: the store's rows by ascending id
};

// Copies what a frame of `world` shows into `into`, reusing its columns' memory: a frame every
// 100 ms then allocates nothing (fresh megabytes would be page-faulted in on every frame).
void capture_frame(const World& world, std::shared_ptr<const PressureSample> pressures, FrameSource& into);
// The per-rod pressures of `world` at a sampling step; null when it has none this step.
std::shared_ptr<const PressureSample> sample_pressures(const World& world);
std::string encode_frame(const FrameSource& source);

}  // namespace rods::server
