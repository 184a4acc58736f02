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

inline double mean_of(const std::vector<double>& x) {
  double sum = 0;
  for (double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

// The standard error of the mean of independent samples x (≥ 2) about `mean`.
inline double standard_error(const std::vector<double>& x, double mean) {
  double var = 0;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= static_cast<double>(x.size() - 1);
  return std::sqrt(var / static_cast<double>(x.size()));
}

// Independent samples (runs of different seeds, say): their mean and its standard error.
inline MeanError mean_and_error(const std::vector<double>& x) {
  const double mean = mean_of(x);
  return {mean, standard_error(x, mean)};
}

inline MeanError block_average(std::vector<double> x) {
  MeanError out;
  out.mean = mean_of(x);
  while (x.size() >= 32) {
    out.error = std::max(out.error, standard_error(x, out.mean));
    std::vector<double> halved(x.size() / 2);
    for (std::size_t k = 0; k < halved.size(); ++k) halved[k] = 0.5 * (x[2 * k] + x[2 * k + 1]);
    x.swap(halved);
  }
  return out;
}

}  // namespace rods::testing
