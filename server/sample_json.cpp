#include "sample_json.hpp"

#include <limits>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace rods::server {
namespace {

using proto::Json;

// Every member of Observables once, so writing and reading cannot drift apart.
template <typename Visit>
void each_field(Observables& o, Visit&& visit) {
  visit("step", o.step);
  visit("time", o.time);
  visit("mu", o.mu);
  visit("n_rods", o.n_rods);
  visit("exits_low", o.exits_low);
  visit("exits_high", o.exits_high);
  visit("divisions", o.divisions);
  visit("mean_length", o.mean_length);
  visit("packing_fraction", o.packing_fraction);
  visit("Q", o.Q);
  visit("director_angle", o.director_angle);
  visit("nematic_xx", o.nematic_xx);
  visit("nematic_xz", o.nematic_xz);
  for (auto [name, stress] : {std::pair{"sigma_paper", &o.sigma_paper}, std::pair{"sigma_love", &o.sigma_love}}) {
    visit((std::string(name) + ".xx").c_str(), stress->xx);
    visit((std::string(name) + ".zz").c_str(), stress->zz);
    visit((std::string(name) + ".xz").c_str(), stress->xz);
    visit((std::string(name) + ".zx").c_str(), stress->zx);
  }
  visit("pressure_x", o.pressure_x);
  visit("pressure_z", o.pressure_z);
  visit("wall_force_low", o.wall_force_low);
  visit("wall_force_high", o.wall_force_high);
  visit("max_overlap", o.max_overlap);
  visit("n_columns", o.n_columns);
  visit("n_columns_q1", o.n_columns_q1);
  visit("n_columns_q3", o.n_columns_q3);
  visit("column_z", o.column_z);
  visit("column_counts", o.column_counts);
  visit("grid_nx", o.grid_nx);
  visit("grid_nz", o.grid_nz);
  visit("field_xx", o.field_xx);
  visit("field_zz", o.field_zz);
  visit("field_xz", o.field_xz);
  visit("field_count", o.field_count);
  visit("profile_z", o.profile_z);
  visit("profile_vz", o.profile_vz);
  visit("profile_vx", o.profile_vx);
  visit("profile_count", o.profile_count);
}

// JSON has no NaN (an empty channel's means): it is written as null and read back as NaN.
double number_from(const Json& j) { return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>(); }

template <typename T>
void read(const Json& j, T& value) {
  if constexpr (std::is_same_v<T, double>) {
    value = number_from(j);
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    value.clear();
    for (const Json& x : j) value.push_back(number_from(x));
  } else {
    j.get_to(value);
  }
}

}  // namespace

Json sample_to_json(const Observables& sample) {
  Json out = {{"version", 1}};
  Observables copy = sample;
  each_field(copy, [&](const char* name, const auto& value) { out[name] = value; });
  return out;
}

Observables sample_from_json(const Json& json) {
  Observables o;
  try {
    if (json.at("version").get<int>() != 1) throw std::invalid_argument("unknown daemon.sample version");
    each_field(o, [&](const char* name, auto& value) { read(json.at(name), value); });
  } catch (const Json::exception& err) {
    throw std::invalid_argument(std::string("checkpoint extension daemon.sample is damaged: ") + err.what());
  }
  return o;
}

}  // namespace rods::server
