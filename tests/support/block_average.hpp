// Mean and standard error of a correlated time series by block averaging (Flyvbjerg and
// Petersen 1989): the largest error estimate over block sizes that leave ≥ 16 blocks.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace rods::testing {

struct MeanError {
  double mean = 0;
  double error = 0;
};

inline MeanError block_average(std::vector<double> x) {
  MeanError out;
  const double n = static_cast<double>(x.size());
  for (double v : x) out.mean += v;
  out.mean /= n;
  while (x.size() >= 32) {
    double var = 0;
    for (double v : x) var += (v - out.mean) * (v - out.mean);
    var /= static_cast<double>(x.size() - 1);
    out.error = std::max(out.error, std::sqrt(var / static_cast<double>(x.size())));
    std::vector<double> halved(x.size() / 2);
    for (std::size_t k = 0; k < halved.size(); ++k) halved[k] = 0.5 * (x[2 * k] + x[2 * k + 1]);
    x.swap(halved);
  }
  return out;
}

}  // namespace rods::testing
