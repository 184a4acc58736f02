#include "observables.hpp"

#include <algorithm>
#include <cmath>

#include "rod_shape.hpp"

namespace rods {

void accumulate_stress(const Params& p, const VirialField& v, Observables& out) {
  const double L = 0.5 * p.Lz;
  const auto nx = p.stress_grid_nx;
  const auto nz = p.stress_grid_nz;
  out.grid_nx = nx;
  out.grid_nz = nz;
  const auto cells = static_cast<std::size_t>(nx * nz);
  out.field_xx.assign(cells, 0.0);
  out.field_zz.assign(cells, 0.0);
  out.field_xz.assign(cells, 0.0);
  out.field_count.assign(cells, 0);
  Stress sum;
  double wall_low = 0.0, wall_high = 0.0;
  const double cell_x = p.Lx / static_cast<double>(nx);
  const double cell_z = p.Lz / static_cast<double>(nz);
  for (std::size_t i = 0; i < v.x.size(); ++i) {
    // The wall at x = −Lx/2 pushes towards +x: the rods push it with the opposite force.
    if (v.wall_fx[i] > 0.0) wall_low -= v.wall_fx[i];
    if (v.wall_fx[i] < 0.0) wall_high -= v.wall_fx[i];
    if (std::fabs(v.z[i]) > L) continue;
    sum.xx += v.xx[i];
    sum.xz += v.xz[i];
    sum.zx += v.zx[i];
    sum.zz += v.zz[i];
    const auto ix = std::clamp<std::int64_t>(
        static_cast<std::int64_t>(std::floor((v.x[i] + 0.5 * p.Lx) / cell_x)), 0, nx - 1);
    const auto iz = std::clamp<std::int64_t>(
        static_cast<std::int64_t>(std::floor((v.z[i] + L) / cell_z)), 0, nz - 1);
    const auto c = static_cast<std::size_t>(iz * nx + ix);
    out.field_xx[c] += v.xx[i];
    out.field_zz[c] += v.zz[i];
    out.field_xz[c] += 0.5 * (v.xz[i] + v.zx[i]);
    out.field_count[c] += 1;
  }
  // σ = (1/(2𝒱)) Σ r ⊗ F ("paper"); Love–Weber = 2σ (MODEL.md §8).
  const double inv_2v = 1.0 / (2.0 * p.Lx * p.Lz);
  out.sigma_paper = {sum.xx * inv_2v, sum.zz * inv_2v, sum.xz * inv_2v, sum.zx * inv_2v};
  out.sigma_love = {2.0 * out.sigma_paper.xx, 2.0 * out.sigma_paper.zz, 2.0 * out.sigma_paper.xz,
                    2.0 * out.sigma_paper.zx};
  out.pressure_x = -out.sigma_paper.xx;
  out.pressure_z = -out.sigma_paper.zz;
  const double inv_2cell = 1.0 / (2.0 * cell_x * cell_z);
  for (std::size_t c = 0; c < cells; ++c) {
    out.field_xx[c] *= inv_2cell;
    out.field_zz[c] *= inv_2cell;
    out.field_xz[c] *= inv_2cell;
  }
  out.wall_force_low = wall_low;
  out.wall_force_high = wall_high;
}

namespace {

double quantile_sorted(const std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const double at = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

void compute_state_observables(const Params& p, const WorldState& s, Observables& out) {
  const RodStore& r = s.rods;
  const std::size_t n = r.size();
  const bool caps = p.length_includes_caps;
  const double L = 0.5 * p.Lz;
  out.step = s.step;
  out.time = s.time;
  out.mu = p.mu;
  out.n_rods = static_cast<std::int64_t>(n);
  out.exits_low = s.exits_low;
  out.exits_high = s.exits_high;
  out.divisions = s.divisions;

  double length_sum = 0.0, area_sum = 0.0, c2 = 0.0, s2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    length_sum += r.length[i];
    area_sum += capsule_area(r.length[i], caps);
    c2 += std::cos(2.0 * r.theta[i]);
    s2 += std::sin(2.0 * r.theta[i]);
  }
  const double inv_n = n > 0 ? 1.0 / static_cast<double>(n) : 0.0;
  out.mean_length = length_sum * inv_n;
  out.packing_fraction = area_sum / (p.Lx * p.Lz);
  // φ = θ − π/2 is the angle to z: cos 2φ = −cos 2θ, sin 2φ = −sin 2θ.
  const double mc = -c2 * inv_n;
  const double ms = -s2 * inv_n;
  out.Q = std::sqrt(mc * mc + ms * ms);
  out.director_angle = n > 0 ? 0.5 * std::atan2(ms, mc) : 0.0;
  // ⟨u_x u_x − 1/2⟩ = ⟨cos 2θ⟩/2, ⟨u_x u_z⟩ = ⟨sin 2θ⟩/2.
  out.nematic_xx = 0.5 * c2 * inv_n;
  out.nematic_xz = 0.5 * s2 * inv_n;

  // Columns: lines z_k = −(L − ℓ0) + k, k = 0.. while z_k < L − ℓ0; a capsule crosses z_k when
  // |z_k − z_c| ≤ h|u_z| + d/2. Counted with a difference array over lines.
  const double z_span = L - p.ell0;
  std::vector<double> columns;
  out.column_z.clear();
  out.column_counts.clear();
  if (z_span > 0.0) {
    const auto n_lines = static_cast<std::int64_t>(std::ceil(2.0 * z_span)) ;
    std::vector<std::int64_t> diff(static_cast<std::size_t>(n_lines + 1), 0);
    for (std::size_t i = 0; i < n; ++i) {
      const double reach = half_length(r.length[i], caps) * std::fabs(std::sin(r.theta[i])) + 0.5;
      const double lo = r.z[i] - reach + z_span;  // in line units from the first line
      const double hi = r.z[i] + reach + z_span;
      const auto k0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil(lo)));
      const auto k1 = std::min<std::int64_t>(n_lines - 1, static_cast<std::int64_t>(std::floor(hi)));
      if (k0 > k1) continue;
      diff[static_cast<std::size_t>(k0)] += 1;
      diff[static_cast<std::size_t>(k1 + 1)] -= 1;
    }
    std::int64_t running = 0;
    for (std::int64_t k = 0; k < n_lines; ++k) {
      running += diff[static_cast<std::size_t>(k)];
      if (-z_span + static_cast<double>(k) < z_span) {
        columns.push_back(static_cast<double>(running));
        out.column_z.push_back(-z_span + static_cast<double>(k));
        out.column_counts.push_back(running);
      }
    }
    std::sort(columns.begin(), columns.end());
  }
  out.n_columns = quantile_sorted(columns, 0.5);
  out.n_columns_q1 = quantile_sorted(columns, 0.25);
  out.n_columns_q3 = quantile_sorted(columns, 0.75);

  const auto bins = static_cast<std::size_t>(p.profile_bins);
  out.profile_z.assign(bins, 0.0);
  out.profile_vz.assign(bins, 0.0);
  out.profile_vx.assign(bins, 0.0);
  out.profile_count.assign(bins, 0);
  const double width = 2.0 * L / static_cast<double>(bins);
  for (std::size_t b = 0; b < bins; ++b) out.profile_z[b] = -L + (static_cast<double>(b) + 0.5) * width;
  for (std::size_t i = 0; i < n; ++i) {
    const auto b = std::clamp<std::int64_t>(
        static_cast<std::int64_t>(std::floor((r.z[i] + L) / width)), 0,
        static_cast<std::int64_t>(bins) - 1);
    out.profile_vz[static_cast<std::size_t>(b)] += r.vz[i];
    out.profile_vx[static_cast<std::size_t>(b)] += r.vx[i];
    out.profile_count[static_cast<std::size_t>(b)] += 1;
  }
  for (std::size_t b = 0; b < bins; ++b) {
    if (out.profile_count[b] > 0) {
      out.profile_vz[b] /= static_cast<double>(out.profile_count[b]);
      out.profile_vx[b] /= static_cast<double>(out.profile_count[b]);
    }
  }
}

}  // namespace rods
