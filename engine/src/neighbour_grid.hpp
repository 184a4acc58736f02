// The cell grid the neighbour lists search (neighbour_list.hpp): a uniform grid over rod centres
// whose cells are, along each axis, no smaller than the largest possible centre distance of a
// listed pair along it (x: 2 max h|u_x| + d + skin; z: 2 max h|u_z| + d + skin), so a rod's
// partners lie in its 3×3 block of cells. The cells follow the rods' shape: in the aligned
// channel (rods along z) they are ~3 d wide and ~10 d long, and a search looks at a quarter of the
// rods that square cells of the longest rod's reach (2 h_max + d + skin) would hold; where the
// rods point every way the two sizes meet.
//
// Why its own object, kept by the list and built on the worker team: a partial rebuild needs
// every rod in the grid however few rods are due, and at 5×10⁴ rods some list is due on every
// step. Built with a margin, one grid serves the partial updates of several steps
// (neighbour_list.cpp, kGridMargin). Built on one thread, with its arrays allocated afresh, the grid was a serial pass over
// every rod per step; now the per-rod part (extent, cell, box) runs on the team and only two
// integer passes (count and place per cell) stay serial. Which grid is built never changes a
// list: the cell size only bounds where partners are looked for, and every candidate is decided
// by the same exact test.
#pragma once

#include <cstdint>
#include <vector>

#include "rods/contact_law.hpp"

namespace rods {

struct NeighbourGrid {
  double x0 = 0, z0 = 0, cell_x = 1, cell_z = 1;
  std::int64_t nx = 1, nz = 1;
  std::vector<std::int32_t> cell_start;  // nx·nz + 1 offsets into cell_rods
  std::vector<std::int32_t> cell_rods;   // rod indices, by cell, ascending within a cell
  std::vector<std::int32_t> rod_cell_x, rod_cell_z;
  std::vector<double> box;               // per rod: xmin, xmax, zmin, zmax of the axis ± cutoff/2
  std::vector<std::int32_t> next_slot;   // the counting sort's next free place per cell (scratch)

  // Rebuilds the grid over `bodies` (n ≥ 1) for pairs within `cutoff` of each other's axes,
  // reusing the arrays of the previous build. With a margin m the grid stays valid while every
  // rod's axis (each point of it, and its half length) has moved by at most m since: boxes grow
  // by m on each side (two rods' current axes within cutoff have boxes, as built, that overlap)
  // and cells by 4m (their centres, as built, are within 2 max h|u_x| + cutoff + 4m along x, and
  // the same along z: each end of an axis, so its half extent h|u_x| along x, and each centre
  // moved by at most m).
  void build(const std::vector<ContactBody>& bodies, double cutoff, int threads, double margin = 0.0);
};

}  // namespace rods
