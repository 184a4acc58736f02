// The browser view's frame (server/frame_encoding.hpp): the layout view.js decodes, each rod
// back within its quantisation step, and pressure 0 marking a rod whose pressure is not known.
#include "frame_encoding.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "rods/proto/json.hpp"
#include "rods/spatial_order.hpp"
#include "rods/world.hpp"
#include "../support/test_world.hpp"

namespace rods::server {
namespace {

struct DecodedRod {
  double x, z, theta, length, speed;
  unsigned pressure;
};

struct Decoded {
  proto::Json header;
  std::vector<DecodedRod> rods;
  std::size_t rod_bytes_at = 0;
};

unsigned u16(const std::string& f, std::size_t at) {
  return static_cast<unsigned char>(f[at]) | (static_cast<unsigned>(static_cast<unsigned char>(f[at + 1])) << 8);
}

// The decoding of server/web/view.js, written again from the header comment of frame_encoding.hpp.
Decoded decode(const std::string& f) {
  Decoded d;
  std::uint32_t h = 0;
  for (int k = 0; k < 4; ++k) h |= static_cast<std::uint32_t>(static_cast<unsigned char>(f[k])) << (8 * k);
  d.header = proto::Json::parse(f.substr(4, h));
  d.rod_bytes_at = (4 + h + 3) / 4 * 4;
  const auto n = d.header.at("n").get<std::size_t>();
  EXPECT_EQ(f.size(), d.rod_bytes_at + n * kRodBytes);
  const double lx = d.header.at("Lx"), z_min = d.header.at("z_min"), z_max = d.header.at("z_max");
  const double l_max = d.header.at("l_max"), v_max = d.header.at("v_max");
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t at = d.rod_bytes_at + i * kRodBytes;
    d.rods.push_back({-0.5 * lx + u16(f, at) / 65535.0 * lx, z_min + u16(f, at + 2) / 65535.0 * (z_max - z_min),
                      u16(f, at + 4) / 65536.0 * std::numbers::pi,
                      static_cast<unsigned char>(f[at + 6]) / 255.0 * l_max,
                      static_cast<unsigned char>(f[at + 7]) / 255.0 * v_max,
                      static_cast<unsigned char>(f[at + 8])});
  }
  return d;
}

TEST(FrameEncoding, EveryRodComesBackWithinItsQuantisationStep) {
  Params p = testing::small_channel();
  p.N0 = 16;
  World world(p);
  for (int k = 0; k < 600; ++k) world.step();  // moving, grown, some sampled
  const RodStore& r = world.state().rods;
  // The store is in spatial order (sorted at step 500): the frame still lists rods by id.
  ASSERT_FALSE(std::is_sorted(r.id.begin(), r.id.end()));
  const std::vector<std::size_t> rows = rows_by_id(r);
  auto sample = std::make_shared<PressureSample>();
  for (std::size_t k = 1; k < rows.size(); ++k) {  // the lowest id was born since the sample
    sample->ids.push_back(r.id[rows[k]]);
    sample->pressure.push_back(k == 1 ? 4.0f : 2.0f);  // the second has the largest: p_max
  }
  sample->ids.push_back(r.id[rows.back()] + 1);  // an id no rod of the frame has: not shown
  sample->pressure.push_back(100.0f);
  FrameSource source;
  capture_frame(world, sample, source);
  const Decoded d = decode(encode_frame(source));

  EXPECT_EQ(d.header.at("step").get<std::int64_t>(), world.state().step);
  EXPECT_DOUBLE_EQ(d.header.at("time").get<double>(), world.state().time);
  EXPECT_DOUBLE_EQ(d.header.at("mu").get<double>(), p.mu);
  EXPECT_DOUBLE_EQ(d.header.at("sample").at("Q").get<double>(), world.observables().Q);
  EXPECT_DOUBLE_EQ(d.header.at("p_max").get<double>(), 4.0);  // not 100: that rod is gone
  ASSERT_EQ(d.rods.size(), r.size());
  const double z_span = d.header.at("z_max").get<double>() - d.header.at("z_min").get<double>();
  for (std::size_t k = 0; k < r.size(); ++k) {
    SCOPED_TRACE(k);
    const std::size_t i = rows[k];  // the frame's k-th rod is the k-th by id
    EXPECT_NEAR(d.rods[k].x, r.x[i], 0.5 * p.Lx / 65535 + 1e-12);
    EXPECT_NEAR(d.rods[k].z, r.z[i], 0.5 * z_span / 65535 + 1e-12);
    // θ and θ + π are the same rod: compare on the circle of period π.
    const double dtheta = std::remainder(d.rods[k].theta - r.theta[i], std::numbers::pi);
    EXPECT_LE(std::abs(dtheta), 0.5 * std::numbers::pi / 65536 + 1e-12);
    EXPECT_NEAR(d.rods[k].length, r.length[i], 0.5 * d.header.at("l_max").get<double>() / 255 + 1e-12);
    EXPECT_NEAR(d.rods[k].speed, std::hypot(r.vx[i], r.vz[i]), 0.5 * d.header.at("v_max").get<double>() / 255 + 1e-12);
  }
  EXPECT_EQ(d.rods[0].pressure, 0u);    // unknown
  EXPECT_EQ(d.rods[1].pressure, 255u);  // p_max
  EXPECT_EQ(d.rods[2].pressure, 128u);  // half of p_max: 1 + round(127)
}

TEST(FrameEncoding, AnEmptyChannelIsAHeaderOnly) {
  Params p = testing::small_channel();
  p.N0 = 1;
  World world(p);
  WorldState s = world.state();
  s.rods.resize(0);
  World empty(p, s);
  FrameSource source;
  capture_frame(world, nullptr, source);  // a full frame first: its columns must not linger
  capture_frame(empty, nullptr, source);
  const Decoded d = decode(encode_frame(source));
  EXPECT_EQ(d.header.at("n").get<std::size_t>(), 0u);
  EXPECT_TRUE(d.rods.empty());
  EXPECT_EQ(d.rod_bytes_at % 4, 0u);
}

}  // namespace
}  // namespace rods::server
