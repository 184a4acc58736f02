// The parameter table: the single description of every parameter (name, type, unit, range,
// whether it may change live) from which validation, TOML loading, the protocol's get/set and
// the documentation are all driven.
#include "rods/params.hpp"

#include <charconv>
#include <cmath>
#include <limits>

#include "rods/nearest_name.hpp"

namespace rods {
namespace {

using Field = std::variant<double Params::*, std::int64_t Params::*, bool Params::*,
                           MassModel Params::*>;

struct Entry {
  ParamSpec spec;
  Field field;
};

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxSeed = 9.2e18;  // seeds are non-negative 63-bit integers

// clang-format off
const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = {
    // name, type, unit, description, min, max, min_exclusive, live, choices
    {{"Lx", ParamType::kReal, "d", "channel width (side walls at x = ±Lx/2)", 2.0, 1e5, false, false, {}}, &Params::Lx},
    {{"Lz", ParamType::kReal, "d", "channel length (open ends at z = ±Lz/2)", 2.0, 1e5, false, false, {}}, &Params::Lz},
    {{"length_includes_caps", ParamType::kBool, "", "rod length l is tip to tip (true) or the cylinder length (false)", 0, 1, false, false, {}}, &Params::length_includes_caps},
    {{"a", ParamType::kReal, "1/time", "mean growth rate", 0.0, 100.0, true, true, {}}, &Params::a},
    {{"ell0", ParamType::kReal, "d", "mean birth length ℓ0 (mean division length 2ℓ0)", 1.0, 1e4, false, true, {}}, &Params::ell0},
    {{"growth_rate_cv", ParamType::kReal, "1", "coefficient of variation of the growth rate a_g", 0.0, 1.0, false, true, {}}, &Params::growth_rate_cv},
    {{"division_length_cv", ParamType::kReal, "1", "coefficient of variation of the division length ℓ_m", 0.0, 1.0, false, true, {}}, &Params::division_length_cv},
    {{"division_kick", ParamType::kReal, "rad", "half-width of the uniform angular kick given to each daughter (when > 0 it replaces division_kick_tip)", 0.0, 1.5707963267948966, false, true, {}}, &Params::division_kick},
    {{"division_kick_tip", ParamType::kReal, "d", "half-width of the sideways move of each daughter's outer tip at division, so the turn is asin(tip/(2h)) for a daughter of half-length h (short rods turn more); used when division_kick is 0", 0.0, 10.0, false, true, {}}, &Params::division_kick_tip},
    {{"division_kick_about_inner_cap", ParamType::kBool, "", "the division kick rotates each daughter about its inner cap centre (the daughters keep touching at one point and cannot overlap) instead of about its own centre", 0, 1, false, true, {}}, &Params::division_kick_about_inner_cap},
    {{"division_kick_room", ParamType::kReal, "d", "extra overlap a kicked daughter may make with the rods touching her parent beyond what the unturned daughter has; a turn that exceeds it is halved (4 times at most) or dropped; 1 leaves the kick unlimited", 0.0, 1.0, false, true, {}}, &Params::division_kick_room},
    {{"division_spin", ParamType::kReal, "1/time", "half-width of the uniform angular-velocity kick given to each daughter at division", 0.0, 1e3, false, true, {}}, &Params::division_spin},
    {{"k_n", ParamType::kReal, "mass/(d^0.5 time^2)", "Hertz contact stiffness", 0.0, 1e12, true, true, {}}, &Params::k_n},
    {{"gamma_n", ParamType::kReal, "1/(time d^alpha)", "normal damping coefficient", 0.0, 1e9, false, true, {}}, &Params::gamma_n},
    {{"gamma_t", ParamType::kReal, "1/(time d^0.5)", "tangential damping coefficient", 0.0, 1e9, false, true, {}}, &Params::gamma_t},
    {{"nu_cc", ParamType::kReal, "1", "rod-rod Coulomb friction coefficient", 0.0, 10.0, false, true, {}}, &Params::nu_cc},
    {{"nu_cw", ParamType::kReal, "1", "rod-wall Coulomb friction coefficient", 0.0, 10.0, false, true, {}}, &Params::nu_cw},
    {{"alpha", ParamType::kReal, "1", "exponent of the overlap in the normal damping term (1/2 or 1 in the literature)", 0.0, 2.0, false, true, {}}, &Params::alpha},
    {{"growth_velocity_in_contacts", ParamType::kBool, "", "include the growth velocity a_g s u in the contact-point velocity", 0, 1, false, true, {}}, &Params::growth_velocity_in_contacts},
    {{"mu", ParamType::kReal, "1/time", "Stokes drag per unit mass", 0.0, 1e4, false, true, {}}, &Params::mu},
    {{"rotational_drag", ParamType::kBool, "", "apply the rotational drag -mu I omega", 0, 1, false, true, {}}, &Params::rotational_drag},
    {{"mass_model", ParamType::kEnum, "", "mass per rod: line (m = l) or volume (m = (pi/4)(l - 1/3))", 0, 1, false, false, {"line", "volume"}}, &Params::mass_model},
    {{"overdamped", ParamType::kBool, "", "first-order (overdamped) dynamics: v = F/(mu m), omega = tau/(mu I) with the contact and wall forces, explicit Euler; needs dt well below mu m / (1.5 k_n delta^0.5)", 0, 1, false, true, {}}, &Params::overdamped},
    {{"overdamped_mu_floor", ParamType::kReal, "1/time", "the overdamped mobility uses max(mu, this), so mu = 0 stays finite", 0.0, 1e4, true, true, {}}, &Params::overdamped_mu_floor},
    {{"dt", ParamType::kReal, "time", "integration time step", 0.0, 1e-2, true, true, {}}, &Params::dt},
    {{"max_overlap", ParamType::kReal, "d", "safety bound on any overlap; beyond it the run stops", 0.0, 0.5, true, true, {}}, &Params::max_overlap},
    {{"neighbour_skin", ParamType::kReal, "d", "Verlet-list skin (performance only; results do not depend on it)", 0.0, 10.0, true, true, {}}, &Params::neighbour_skin},
    {{"N0", ParamType::kInt, "", "number of rods at t = 0", 0.0, 1e6, false, false, {}}, &Params::N0},
    {{"seed", ParamType::kInt, "", "seed of every random draw", 0.0, kMaxSeed, false, false, {}}, &Params::seed},
    {{"sample_interval", ParamType::kReal, "time", "interval between observable samples", 0.0, 1e6, true, true, {}}, &Params::sample_interval},
    {{"stress_grid_nx", ParamType::kInt, "", "local stress grid cells across the channel", 1.0, 10000.0, false, false, {}}, &Params::stress_grid_nx},
    {{"stress_grid_nz", ParamType::kInt, "", "local stress grid cells along the channel", 1.0, 10000.0, false, false, {}}, &Params::stress_grid_nz},
    {{"profile_bins", ParamType::kInt, "", "bins of the velocity profile along z", 1.0, 100000.0, false, false, {}}, &Params::profile_bins},
    {{"snapshot_interval", ParamType::kReal, "time", "interval between recorded rod snapshots (taken at the first sample at or after each multiple; 0: none)", 0.0, 1e9, false, true, {}}, &Params::snapshot_interval},
    {{"field_interval", ParamType::kReal, "time", "interval between recorded stress grids and velocity profiles (at samples, as snapshots; 0: none)", 0.0, 1e9, false, true, {}}, &Params::field_interval},
    {{"threads", ParamType::kInt, "", "threads of the force loop (results do not depend on it)", 1.0, 256.0, false, true, {}}, &Params::threads},
  };
  return table;
}
// clang-format on

const Entry& entry_or_throw(std::string_view name) {
  for (const Entry& e : entries()) {
    if (e.spec.name == name) return e;
  }
  std::string known;
  std::vector<std::string_view> names;
  for (const Entry& e : entries()) {
    if (!known.empty()) known += ", ";
    known += e.spec.name;
    names.push_back(e.spec.name);
  }
  const auto nearest = nearest_name(name, names);
  throw ParamError(std::string(name), "", known,
                   "unknown parameter '" + std::string(name) + "'" +
                       (nearest ? " (did you mean '" + *nearest + "'?)" : "") + "; known parameters: " + known);
}

// The shortest text that reads back as the same double (0.1, not 0.10000000000000001): plain
// digits while they stay short (100000, 0.0002), else with an exponent (1e+12, 9.2e+18).
std::string number_text(double x) {
  char text[400];
  std::to_chars_result r = std::to_chars(text, text + sizeof text, x, std::chars_format::fixed);
  if (r.ec != std::errc() || r.ptr - text > 12) r = std::to_chars(text, text + sizeof text, x);
  return r.ec == std::errc() ? std::string(text, r.ptr) : "?";
}

const char* type_name(ParamType type) {
  switch (type) {
    case ParamType::kBool: return "a boolean";
    case ParamType::kInt: return "an integer";
    case ParamType::kReal: return "a number";
    case ParamType::kEnum: return "a string";
  }
  return "?";
}

[[noreturn]] void throw_range(const ParamSpec& spec, const ParamValue& value) {
  throw ParamError(std::string(spec.name), format_param_value(value), allowed_text(spec),
                   "parameter '" + std::string(spec.name) + "' = " + format_param_value(value) +
                       " is out of range; allowed: " + allowed_text(spec) +
                       (spec.unit.empty() ? "" : " [" + std::string(spec.unit) + "]"));
}

[[noreturn]] void throw_type(const ParamSpec& spec, const ParamValue& value) {
  throw ParamError(std::string(spec.name), format_param_value(value), allowed_text(spec),
                   "parameter '" + std::string(spec.name) + "' must be " + type_name(spec.type) +
                       " (allowed: " + allowed_text(spec) + "), got " + format_param_value(value));
}

bool in_range(const ParamSpec& spec, double x) {
  if (!std::isfinite(x)) return false;
  if (spec.min_exclusive ? !(x > spec.min) : !(x >= spec.min)) return false;
  return x <= spec.max;
}

}  // namespace

const std::vector<ParamSpec>& param_specs() {
  static const std::vector<ParamSpec> specs = [] {
    std::vector<ParamSpec> out;
    for (const Entry& e : entries()) out.push_back(e.spec);
    return out;
  }();
  return specs;
}

const ParamSpec* find_param_spec(std::string_view name) {
  for (const ParamSpec& s : param_specs()) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

std::string allowed_text(const ParamSpec& spec) {
  switch (spec.type) {
    case ParamType::kBool: return "true | false";
    case ParamType::kEnum: {
      std::string out;
      for (auto c : spec.choices) {
        if (!out.empty()) out += " | ";
        out += c;
      }
      return out;
    }
    case ParamType::kInt:
      return "integer in [" + number_text(spec.min) + ", " + number_text(spec.max) + "]";
    case ParamType::kReal:
      return std::string(spec.min_exclusive ? "(" : "[") + number_text(spec.min) + ", " +
             (spec.max == kInf ? "inf)" : number_text(spec.max) + "]");
  }
  return "";
}

std::string format_param_value(const ParamValue& value) {
  return std::visit(
      [](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, bool>) return v ? "true" : "false";
        else if constexpr (std::is_same_v<T, std::int64_t>) return std::to_string(v);
        else if constexpr (std::is_same_v<T, double>) return number_text(v);
        else return "\"" + v + "\"";
      },
      value);
}

ParamValue get_param(const Params& params, std::string_view name) {
  const Entry& e = entry_or_throw(name);
  return std::visit(
      [&](auto member) -> ParamValue {
        using M = std::decay_t<decltype(params.*member)>;
        if constexpr (std::is_same_v<M, MassModel>) {
          return std::string(e.spec.choices[params.*member == MassModel::kLine ? 0 : 1]);
        } else {
          return params.*member;
        }
      },
      e.field);
}

void set_param(Params& params, std::string_view name, const ParamValue& value) {
  const Entry& e = entry_or_throw(name);
  const ParamSpec& spec = e.spec;
  std::visit(
      [&](auto member) {
        using M = std::decay_t<decltype(params.*member)>;
        if constexpr (std::is_same_v<M, bool>) {
          const bool* b = std::get_if<bool>(&value);
          if (b == nullptr) throw_type(spec, value);
          params.*member = *b;
        } else if constexpr (std::is_same_v<M, std::int64_t>) {
          const std::int64_t* i = std::get_if<std::int64_t>(&value);
          std::int64_t v = 0;
          if (i != nullptr) {
            v = *i;
          } else if (const double* d = std::get_if<double>(&value);
                     d != nullptr && std::isfinite(*d) && std::floor(*d) == *d &&
                     std::fabs(*d) < 9e15) {
            v = static_cast<std::int64_t>(*d);  // 12.0 from JSON is the integer 12
          } else {
            throw_type(spec, value);
          }
          if (!in_range(spec, static_cast<double>(v))) throw_range(spec, ParamValue{v});
          params.*member = v;
        } else if constexpr (std::is_same_v<M, double>) {
          double v = 0;
          if (const double* d = std::get_if<double>(&value)) v = *d;
          else if (const std::int64_t* i = std::get_if<std::int64_t>(&value)) v = static_cast<double>(*i);
          else throw_type(spec, value);
          if (!in_range(spec, v)) throw_range(spec, ParamValue{v});
          params.*member = v;
        } else {
          const std::string* s = std::get_if<std::string>(&value);
          if (s == nullptr) throw_type(spec, value);
          for (std::size_t k = 0; k < spec.choices.size(); ++k) {
            if (spec.choices[k] == *s) {
              params.*member = k == 0 ? MassModel::kLine : MassModel::kVolume;
              return;
            }
          }
          throw_range(spec, value);
        }
      },
      e.field);
}

void validate(const Params& p) {
  // Each field against its own range: re-set it through the checked path.
  Params scratch = p;
  for (const Entry& e : entries()) set_param(scratch, e.spec.name, get_param(p, e.spec.name));

  auto require = [](bool ok, std::string key, std::string value, std::string allowed,
                    std::string why) {
    if (!ok) throw ParamError(std::move(key), std::move(value), allowed, std::move(why));
  };
  // Initial centres are drawn in |x| < Lx/2 − ℓ0 (MODEL.md §7): that band must exist.
  require(p.Lx / 2.0 > p.ell0, "ell0", format_param_value(p.ell0),
          "< Lx/2 = " + format_param_value(p.Lx / 2.0),
          "parameter 'ell0' = " + format_param_value(p.ell0) +
              " leaves no room for initial rods: need ell0 < Lx/2 = " +
              format_param_value(p.Lx / 2.0) + " (increase Lx or decrease ell0)");
  require(p.sample_interval >= p.dt, "sample_interval", format_param_value(p.sample_interval),
          ">= dt = " + format_param_value(p.dt),
          "parameter 'sample_interval' = " + format_param_value(p.sample_interval) +
              " is shorter than the time step dt = " + format_param_value(p.dt));
  // With caps excluded a rod of cylinder length below 0 makes no sense; with caps included the
  // shortest rod is a disk, l = d. Birth lengths are ≥ ℓ_m/2 ≥ d, so ℓ0 ≥ 1 suffices.
}

Params params_absent_from_older_files() {
  Params p;
  p.division_kick_tip = 0.0;
  p.division_kick_about_inner_cap = false;
  p.division_kick_room = kUnlimitedKickRoom;
  p.division_spin = 0.0;
  return p;
}

std::vector<std::string> changed_params(const Params& before, const Params& after) {
  std::vector<std::string> out;
  for (const Entry& e : entries()) {
    if (get_param(before, e.spec.name) != get_param(after, e.spec.name)) {
      out.emplace_back(e.spec.name);
    }
  }
  return out;
}

}  // namespace rods
