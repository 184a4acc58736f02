#include "frame_encoding.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "rods/proto/json.hpp"
#include "rods/spatial_order.hpp"

namespace rods::server {
namespace {

// Maps v in [lo, hi] onto 0..top, rounding to nearest and clamping outside the range.
unsigned quantise(double v, double lo, double hi, unsigned top) {
  if (!(hi > lo)) return 0;
  const double q = std::round((v - lo) / (hi - lo) * top);
  return static_cast<unsigned>(std::clamp(q, 0.0, static_cast<double>(top)));
}

void put_u16(std::string& out, std::size_t at, unsigned v) {
  out[at] = static_cast<char>(v & 0xffu);
  out[at + 1] = static_cast<char>((v >> 8) & 0xffu);
}

}  // namespace

void capture_frame(const World& world, std::shared_ptr<const PressureSample> pressures, FrameSource& f) {
  const Params& p = world.params();
  const WorldState& s = world.state();
  const Observables& o = world.observables();
  f.step = s.step;
  f.time = s.time;
  f.Lx = p.Lx;
  f.Lz = p.Lz;
  f.mu = p.mu;
  f.caps = p.length_includes_caps;
  f.sample_step = o.step;
  f.sample_time = o.time;
  f.sample_mu = o.mu;
  f.Q = o.Q;
  f.sigma_xx = o.sigma_paper.xx;
  f.sigma_zz = o.sigma_paper.zz;
  f.n_columns = o.n_columns;
  // The rods by ascending id (the store is in spatial order, rods/spatial_order.hpp).
  const RodStore& r = s.rods;
  rows_by_id(r, f.rows);
  auto gather = [&f](auto& out, const auto& column) {
    out.resize(f.rows.size());
    for (std::size_t k = 0; k < f.rows.size(); ++k) out[k] = column[f.rows[k]];
  };
  gather(f.id, r.id);
  const std::pair<std::vector<double>*, const std::vector<double>*> columns[] = {
      {&f.x, &r.x}, {&f.z, &r.z}, {&f.theta, &r.theta}, {&f.length, &r.length},
      {&f.vx, &r.vx}, {&f.vz, &r.vz}};
  for (const auto& [out, column] : columns) gather(*out, *column);
  f.pressures = std::move(pressures);
}

std::shared_ptr<const PressureSample> sample_pressures(const World& world) {
  const RodVirial v = world.rod_virial();
  const RodStore& rods = world.state().rods;
  if (v.xx.size() != rods.size()) return nullptr;
  auto sample = std::make_shared<PressureSample>();
  const std::vector<std::size_t> rows = rows_by_id(rods);  // ids ascend, as encode_frame merges
  sample->ids.resize(rows.size());
  sample->pressure.resize(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::size_t i = rows[k];
    sample->ids[k] = rods.id[i];
    sample->pressure[k] = static_cast<float>(-0.5 * (v.xx[i] + v.zz[i]));
  }
  return sample;
}

std::string encode_frame(const FrameSource& f) {
  const std::size_t n = f.id.size();
  // Each rod's pressure from the sample, merged by id (both ascend); NaN for rods born since.
  std::vector<float> pressure(n, std::numeric_limits<float>::quiet_NaN());
  if (f.pressures) {
    const auto& ids = f.pressures->ids;
    for (std::size_t i = 0, k = 0; i < n && k < ids.size(); ++i) {
      while (k < ids.size() && ids[k] < f.id[i]) ++k;
      if (k < ids.size() && ids[k] == f.id[i]) pressure[i] = f.pressures->pressure[k];
    }
  }
  // The ranges of this frame: a rod leaving through an open end may poke beyond ±Lz/2 by up to
  // its length before outflow removes it, so z spans the channel plus the longest rod.
  std::vector<double> speed(n);
  double l_max = 0.0, v_max = 0.0, p_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    speed[i] = std::sqrt(f.vx[i] * f.vx[i] + f.vz[i] * f.vz[i]);
    l_max = std::max(l_max, f.length[i]);
    v_max = std::max(v_max, speed[i]);
    if (std::isfinite(pressure[i])) p_max = std::max(p_max, double(pressure[i]));
  }
  const double z_max = 0.5 * f.Lz + l_max + 1.0;
  const double z_min = -z_max;

  const proto::Json header = {
      {"step", f.step}, {"time", f.time}, {"n", n}, {"Lx", f.Lx}, {"Lz", f.Lz},
      {"caps", f.caps}, {"mu", f.mu},
      {"z_min", z_min}, {"z_max", z_max}, {"l_max", l_max}, {"v_max", v_max}, {"p_max", p_max},
      {"sample", {{"step", f.sample_step}, {"time", f.sample_time}, {"mu", f.sample_mu}, {"Q", f.Q},
                  {"sigma_xx", f.sigma_xx}, {"sigma_zz", f.sigma_zz}, {"n_columns", f.n_columns}}}};
  const std::string text = header.dump();

  const std::size_t rods_at = (4 + text.size() + 3) / 4 * 4;
  std::string out(rods_at + n * kRodBytes, '\0');
  const auto h = static_cast<std::uint32_t>(text.size());
  for (int k = 0; k < 4; ++k) out[k] = static_cast<char>((h >> (8 * k)) & 0xffu);
  std::copy(text.begin(), text.end(), out.begin() + 4);

  const double half_x = 0.5 * f.Lx;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t at = rods_at + i * kRodBytes;
    const double theta = f.theta[i] - std::numbers::pi * std::floor(f.theta[i] / std::numbers::pi);
    put_u16(out, at, quantise(f.x[i], -half_x, half_x, 65535));
    put_u16(out, at + 2, quantise(f.z[i], z_min, z_max, 65535));
    put_u16(out, at + 4, quantise(theta, 0.0, std::numbers::pi, 65536) & 0xffffu);  // π wraps to 0
    out[at + 6] = static_cast<char>(quantise(f.length[i], 0.0, l_max, 255));
    out[at + 7] = static_cast<char>(quantise(speed[i], 0.0, v_max, 255));
    const bool known = std::isfinite(pressure[i]);
    out[at + 8] = static_cast<char>(known ? 1 + quantise(pressure[i], 0.0, p_max, 254) : 0);
  }
  return out;
}

}  // namespace rods::server
