// The neighbour lists' cell grid (neighbour_grid.hpp): every rod in exactly the cell of its
// centre, each cell's rods ascending, cells no smaller than a listed pair's centre distance, and
// the same grid for any thread count, also when rebuilt over a different set of rods.
#include "neighbour_grid.hpp"
#include "../support/random_bodies.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

namespace rods {
namespace {

using testing::random_bodies;

void expect_same_grid(const NeighbourGrid& a, const NeighbourGrid& b) {
  EXPECT_EQ(a.x0, b.x0);
  EXPECT_EQ(a.z0, b.z0);
  EXPECT_EQ(a.cell_x, b.cell_x);
  EXPECT_EQ(a.cell_z, b.cell_z);
  EXPECT_EQ(a.nx, b.nx);
  EXPECT_EQ(a.nz, b.nz);
  EXPECT_EQ(a.cell_start, b.cell_start);
  EXPECT_EQ(a.cell_rods, b.cell_rods);
  EXPECT_EQ(a.rod_cell_x, b.rod_cell_x);
  EXPECT_EQ(a.rod_cell_z, b.rod_cell_z);
  EXPECT_EQ(a.box, b.box);
}

void expect_each_rod_in_its_cell(const NeighbourGrid& grid, const std::vector<ContactBody>& bodies,
                                 double cutoff) {
  double reach_x = 0, reach_z = 0;
  for (const ContactBody& b : bodies) {
    reach_x = std::max(reach_x, b.h * std::fabs(b.ux));
    reach_z = std::max(reach_z, b.h * std::fabs(b.uz));
  }
  EXPECT_GE(grid.cell_x, 2.0 * reach_x + cutoff);
  EXPECT_GE(grid.cell_z, 2.0 * reach_z + cutoff);
  ASSERT_EQ(grid.cell_start.size(), static_cast<std::size_t>(grid.nx * grid.nz + 1));
  ASSERT_EQ(grid.cell_start.back(), static_cast<std::int32_t>(bodies.size()));
  std::vector<int> seen(bodies.size(), 0);
  for (std::size_t c = 0; c + 1 < grid.cell_start.size(); ++c) {
    for (std::int32_t k = grid.cell_start[c]; k < grid.cell_start[c + 1]; ++k) {
      const auto i = static_cast<std::size_t>(grid.cell_rods[static_cast<std::size_t>(k)]);
      seen[i] += 1;
      EXPECT_EQ(static_cast<std::size_t>(grid.rod_cell_z[i] * grid.nx + grid.rod_cell_x[i]), c);
      if (k > grid.cell_start[c]) {
        EXPECT_LT(grid.cell_rods[static_cast<std::size_t>(k - 1)], static_cast<std::int32_t>(i));
      }
      // The cell holds the centre (up to rounding in the division by the cell size).
      EXPECT_LE(grid.x0 + grid.rod_cell_x[i] * grid.cell_x, bodies[i].x + 1e-9);
      EXPECT_LE(grid.z0 + grid.rod_cell_z[i] * grid.cell_z, bodies[i].z + 1e-9);
    }
  }
  for (std::size_t i = 0; i < bodies.size(); ++i) EXPECT_EQ(seen[i], 1) << "rod " << i;
}

TEST(NeighbourGrid, EveryRodInItsCellAndTheSameGridForAnyThreadCount) {
  std::mt19937_64 rng(11);
  const double cutoff = 1.5;
  NeighbourGrid reused;  // rebuilt over colonies of different sizes, as the list does
  for (int n : {1, 2, 7, 600, 5000, 300}) {
    const auto bodies = random_bodies(rng, n, 30.0, 200.0);
    NeighbourGrid one;
    one.build(bodies, cutoff, 1);
    expect_each_rod_in_its_cell(one, bodies, cutoff);
    for (int threads : {2, 3}) {
      reused.build(bodies, cutoff, threads);
      expect_same_grid(one, reused);
    }
  }
}

// A grid built with margin m must still hold, in adjacent cells, every pair whose axes come
// within the cutoff after each point of every axis has moved by at most m (neighbour_grid.hpp).
// Two upright rods (reach 0: cells of c + 4m across) whose centres start c + 2m apart, placed so
// that cells of only c across (the margin left out) would put them two cells apart; each then
// moves m toward the other.
TEST(NeighbourGrid, PairsThatCloseInByTheMarginStayInAdjacentCells) {
  const double cutoff = 1.5, margin = 0.1;
  auto upright = [](double x, double z) { return ContactBody{x, z, 0.0, 1.0, 1.0, 0, 0, 0, 0, 1}; };
  const double a = 2.0 * cutoff + 1e-3;                    // cell 2 of width c, cell 1 of c + 4m
  const double b = a - (cutoff + 2.0 * margin - 1e-3);     // cell 0 of either
  std::vector<ContactBody> bodies{upright(0.0, 0.0), upright(a, 0.0), upright(b, 0.0)};
  NeighbourGrid grid;
  grid.build(bodies, cutoff, 1, margin);
  EXPECT_GE(grid.cell_x, cutoff + 4.0 * margin);
  // Each moves by m towards the other: now closer than the cutoff.
  bodies[1].x -= margin;
  bodies[2].x += margin;
  ASSERT_LT(bodies[1].x - bodies[2].x, cutoff);
  EXPECT_LE(std::abs(grid.rod_cell_x[1] - grid.rod_cell_x[2]), 1);
  EXPECT_LE(std::abs(grid.rod_cell_z[1] - grid.rod_cell_z[2]), 1);
}

// Rods along z (the aligned channel) get cells narrow across the rods and long along them.
TEST(NeighbourGrid, CellsFollowTheRodsShape) {
  std::mt19937_64 rng(12);
  const double cutoff = 1.5;
  const auto aligned = testing::aligned_bodies(rng, 600, 27.5, 27.5, 0.05);
  NeighbourGrid grid;
  grid.build(aligned, cutoff, 1);
  expect_each_rod_in_its_cell(grid, aligned, cutoff);
  EXPECT_LT(grid.cell_x, 2.0 * 3.5 * 0.05 + cutoff + 1e-12);  // h < 3.5, |u_x| ≤ sin 0.05
  EXPECT_GT(grid.cell_z, 2.0 * grid.cell_x);
}

}  // namespace
}  // namespace rods
