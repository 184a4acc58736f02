#include "rods/spatial_order.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rods {

std::vector<std::size_t> spatial_order(const RodStore& rods) {
  const std::size_t n = rods.size();
  std::vector<std::int64_t> slab(n);
  for (std::size_t i = 0; i < n; ++i) slab[i] = static_cast<std::int64_t>(std::floor(rods.z[i]));
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (slab[a] != slab[b]) return slab[a] < slab[b];
    if (rods.x[a] != rods.x[b]) return rods.x[a] < rods.x[b];
    return rods.id[a] < rods.id[b];
  });
  return order;
}

void rows_by_id(const RodStore& rods, std::vector<std::size_t>& rows) {
  rows.resize(rods.size());
  std::iota(rows.begin(), rows.end(), std::size_t{0});
  if (!std::is_sorted(rods.id.begin(), rods.id.end())) {
    std::sort(rows.begin(), rows.end(),
              [&](std::size_t a, std::size_t b) { return rods.id[a] < rods.id[b]; });
  }
}

std::vector<std::size_t> rows_by_id(const RodStore& rods) {
  std::vector<std::size_t> rows;
  rows_by_id(rods, rows);
  return rows;
}

bool is_identity(const std::vector<std::size_t>& order) {
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (order[k] != k) return false;
  }
  return true;
}

}  // namespace rods
