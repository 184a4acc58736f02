#include "neighbour_grid.hpp"

#include <algorithm>
#include <cmath>

#include "worker_team.hpp"

namespace rods {
namespace {

// The centres' bounding box and the largest half extents of an axis along x and z, h|u_x| and
// h|u_z|, of one part of the rods or of all.
struct Extent {
  double reach_x = 0, reach_z = 0, xmin = 0, xmax = 0, zmin = 0, zmax = 0;
  bool empty = true;

  void add(const ContactBody& b) {
    add(Extent{b.h * std::fabs(b.ux), b.h * std::fabs(b.uz), b.x, b.x, b.z, b.z, false});
  }
  void add(const Extent& e) {
    if (e.empty) return;
    reach_x = std::max(reach_x, e.reach_x);
    reach_z = std::max(reach_z, e.reach_z);
    xmin = empty ? e.xmin : std::min(xmin, e.xmin);
    xmax = empty ? e.xmax : std::max(xmax, e.xmax);
    zmin = empty ? e.zmin : std::min(zmin, e.zmin);
    zmax = empty ? e.zmax : std::max(zmax, e.zmax);
    empty = false;
  }
};

}  // namespace

void NeighbourGrid::build(const std::vector<ContactBody>& bodies, double cutoff, int threads,
                          double margin) {
  const std::size_t n = bodies.size();
  // Minima and maxima are exact in any order; the parts are combined in part order all the same.
  std::vector<Extent> per_part(static_cast<std::size_t>(part_count(threads, n)));
  for_parts(threads, n, [&](std::size_t begin, std::size_t end, int part) {
    Extent e;
    for (std::size_t i = begin; i < end; ++i) e.add(bodies[i]);
    per_part[static_cast<std::size_t>(part)] = e;
  });
  Extent all;
  for (const Extent& e : per_part) all.add(e);
  cell_x = 2.0 * all.reach_x + cutoff + 4.0 * margin;
  cell_z = 2.0 * all.reach_z + cutoff + 4.0 * margin;
  // Keep the grid no larger than a few cells per rod, whatever the spread of the centres.
  const double max_cells = 4.0 * static_cast<double>(n) + 64.0;
  while (((all.xmax - all.xmin) / cell_x + 1.0) * ((all.zmax - all.zmin) / cell_z + 1.0) > max_cells) {
    cell_x *= 2.0;
    cell_z *= 2.0;
  }
  x0 = all.xmin;
  z0 = all.zmin;
  nx = static_cast<std::int64_t>((all.xmax - all.xmin) / cell_x) + 1;
  nz = static_cast<std::int64_t>((all.zmax - all.zmin) / cell_z) + 1;
  rod_cell_x.resize(n);
  rod_cell_z.resize(n);
  box.resize(4 * n);
  const double half = 0.5 * cutoff + margin;
  for_parts(threads, n, [&](std::size_t begin, std::size_t end, int) {
    for (std::size_t i = begin; i < end; ++i) {
      const ContactBody& b = bodies[i];
      rod_cell_x[i] = static_cast<std::int32_t>(
          std::min<std::int64_t>(nx - 1, static_cast<std::int64_t>((b.x - x0) / cell_x)));
      rod_cell_z[i] = static_cast<std::int32_t>(
          std::min<std::int64_t>(nz - 1, static_cast<std::int64_t>((b.z - z0) / cell_z)));
      const double ex = b.h * std::fabs(b.ux) + half;
      const double ez = b.h * std::fabs(b.uz) + half;
      box[4 * i + 0] = b.x - ex;
      box[4 * i + 1] = b.x + ex;
      box[4 * i + 2] = b.z - ez;
      box[4 * i + 3] = b.z + ez;
    }
  });
  // The counting sort by cell stays serial: two passes of integer work, in index order so each
  // cell lists its rods ascending.
  cell_start.assign(static_cast<std::size_t>(nx * nz + 1), 0);
  auto cell_of = [&](std::size_t i) {
    return static_cast<std::size_t>(rod_cell_z[i] * nx + rod_cell_x[i]);
  };
  for (std::size_t i = 0; i < n; ++i) cell_start[cell_of(i) + 1] += 1;
  for (std::size_t c = 1; c < cell_start.size(); ++c) cell_start[c] += cell_start[c - 1];
  cell_rods.resize(n);
  next_slot.assign(cell_start.begin(), cell_start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    cell_rods[static_cast<std::size_t>(next_slot[cell_of(i)]++)] = static_cast<std::int32_t>(i);
  }
}

}  // namespace rods
