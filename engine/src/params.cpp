// The parameter table: the single description of every parameter (name, type, unit, range,
// whether it may change live) from which validation, TOML loading, the protocol's get/set and
// the documentation are all driven.
#include "rods/params.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <limits>

#include "rods/nearest_name.hpp"

namespace rods {
namespace {

using Field = std::variant<double Params::*, std::int64_t Params::*, bool Params::*,
                           MassModel Params::*, ContactRule Params::*>;

struct Entry {
  ParamSpec spec;
  Field field;
};

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxSeed = 9.2e18;  // seeds are non-negative 63-bit integers

// The number of fields of an aggregate as brace initialization counts them: the largest n for
// which T{f1, ..., fn} compiles with initializers that convert to any type.
struct AnyField {
  template <class T>
  operator T() const;  // never defined: only asked about in unevaluated contexts
};
template <class T, class... Fields>
constexpr std::size_t field_count() {
  if constexpr (requires { T{Fields{}..., AnyField{}}; }) {
    return field_count<T, Fields..., AnyField>();
  } else {
    return sizeof...(Fields);
  }
}

// clang-format off
// A row leaves out what is false or empty (min_exclusive, choices): designated initializers
// value-initialize what they omit, which is what GCC's missing-initializer warning is about.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
const auto& entries() {
  static const auto table = std::to_array<Entry>({
    // Every field of Params exactly once: the static_assert below counts them, and
    // tests/engine/params_test.cpp checks that each name reaches a field of its own.
    // Channel (MODEL.md §1).
    {.spec = {.name = "Lx", .type = ParamType::kReal, .unit = "d", .description = "channel width (side walls at x = ±Lx/2)", .min = 2.0, .max = 1e5, .live = false}, .field = &Params::Lx},
    {.spec = {.name = "Lz", .type = ParamType::kReal, .unit = "d", .description = "channel length (open ends at z = ±Lz/2)", .min = 2.0, .max = 1e5, .live = false}, .field = &Params::Lz},
    {.spec = {.name = "length_includes_caps", .type = ParamType::kBool, .unit = "", .description = "rod length l is tip to tip (true) or the cylinder length (false)", .min = 0, .max = 1, .live = false}, .field = &Params::length_includes_caps},
    // Growth and division (MODEL.md §2).
    {.spec = {.name = "a", .type = ParamType::kReal, .unit = "1/time", .description = "mean growth rate", .min = 0.0, .max = 100.0, .min_exclusive = true, .live = true}, .field = &Params::a},
    {.spec = {.name = "ell0", .type = ParamType::kReal, .unit = "d", .description = "mean birth length ℓ0 (mean division length 2ℓ0)", .min = 1.0, .max = 1e4, .live = true}, .field = &Params::ell0},
    {.spec = {.name = "growth_rate_cv", .type = ParamType::kReal, .unit = "1", .description = "coefficient of variation of the growth rate a_g", .min = 0.0, .max = 1.0, .live = true}, .field = &Params::growth_rate_cv},
    {.spec = {.name = "division_length_cv", .type = ParamType::kReal, .unit = "1", .description = "coefficient of variation of the division length ℓ_m", .min = 0.0, .max = 1.0, .live = true}, .field = &Params::division_length_cv},
    {.spec = {.name = "growth_arrest_overlap", .type = ParamType::kReal, .unit = "d", .description = "a rod whose deepest overlap with another rod or a wall reaches this stops growing (growth rate a_g max(0, 1 - delta/this), the overlaps at the start of each step); 0 turns it off", .min = 0.0, .max = 1.0, .live = true}, .field = &Params::growth_arrest_overlap},
    // Division noise (MODEL.md §2).
    {.spec = {.name = "division_kick", .type = ParamType::kReal, .unit = "rad", .description = "half-width of the uniform angular kick given to each daughter (when > 0 it replaces division_kick_tip)", .min = 0.0, .max = 1.5707963267948966, .live = true}, .field = &Params::division_kick},
    {.spec = {.name = "division_kick_tip", .type = ParamType::kReal, .unit = "d", .description = "half-width of the sideways move of each daughter's outer tip at division, so the turn is asin(tip/(2h)) for a daughter of half-length h (short rods turn more); used when division_kick is 0", .min = 0.0, .max = 10.0, .live = true}, .field = &Params::division_kick_tip},
    {.spec = {.name = "division_kick_about_inner_cap", .type = ParamType::kBool, .unit = "", .description = "the division kick rotates each daughter about its inner cap centre (the daughters keep touching at one point and cannot overlap) instead of about its own centre", .min = 0, .max = 1, .live = true}, .field = &Params::division_kick_about_inner_cap},
    {.spec = {.name = "division_kick_room", .type = ParamType::kReal, .unit = "d", .description = "extra overlap a kicked daughter may make with the rods touching her parent beyond what the unturned daughter has; a turn that exceeds it is halved (4 times at most) or dropped; 1 leaves the kick unlimited", .min = 0.0, .max = 1.0, .live = true}, .field = &Params::division_kick_room},
    {.spec = {.name = "division_spin", .type = ParamType::kReal, .unit = "1/time", .description = "half-width of the uniform angular-velocity kick given to each daughter at division", .min = 0.0, .max = 1e3, .live = true}, .field = &Params::division_spin},
    {.spec = {.name = "division_under_load", .type = ParamType::kBool, .unit = "", .description = "each pair of daughters is born overlapping by the depth whose Hertz force k_n delta^(3/2) equals the axial load their parent carried across her middle (from her contacts at the division), so a compressed column does not receive a step load when a rod in it divides; off: daughters are born just touching", .min = 0, .max = 1, .live = true}, .field = &Params::division_under_load},
    // Contacts (MODEL.md §3, §4).
    {.spec = {.name = "k_n", .type = ParamType::kReal, .unit = "mass/(d^0.5 time^2)", .description = "Hertz contact stiffness", .min = 0.0, .max = 1e12, .min_exclusive = true, .live = true}, .field = &Params::k_n},
    {.spec = {.name = "gamma_n", .type = ParamType::kReal, .unit = "1/(time d^alpha)", .description = "normal damping coefficient", .min = 0.0, .max = 1e9, .live = true}, .field = &Params::gamma_n},
    {.spec = {.name = "gamma_t", .type = ParamType::kReal, .unit = "1/(time d^0.5)", .description = "tangential damping coefficient", .min = 0.0, .max = 1e9, .live = true}, .field = &Params::gamma_t},
    // Friction and the contact-point velocity (MODEL.md §4).
    {.spec = {.name = "nu_cc", .type = ParamType::kReal, .unit = "1", .description = "rod-rod Coulomb friction coefficient", .min = 0.0, .max = 10.0, .live = true}, .field = &Params::nu_cc},
    {.spec = {.name = "nu_cw", .type = ParamType::kReal, .unit = "1", .description = "rod-wall Coulomb friction coefficient", .min = 0.0, .max = 10.0, .live = true}, .field = &Params::nu_cw},
    // The contact law in units of the growth stress (MODEL.md §3; issue 10, target T2).
    {.spec = {.name = "contact_scales_with_growth", .type = ParamType::kBool, .unit = "", .description = "k_n and contact_core_stiffness are given for a = 1 and act as k (a/(1/time))^2, gamma_n and gamma_t as gamma (a/(1/time)): the contact law is set in units of the growth stress, so at mu = 0 a run at any a is the a = 1 run in a rescaled time (take dt proportional to 1/a); off: the values act as given, whatever a", .min = 0, .max = 1, .live = true}, .field = &Params::contact_scales_with_growth},
    {.spec = {.name = "alpha", .type = ParamType::kReal, .unit = "1", .description = "exponent of the overlap in the normal damping term (1/2 or 1 in the literature)", .min = 0.0, .max = 2.0, .live = true}, .field = &Params::alpha},
    {.spec = {.name = "growth_velocity_in_contacts", .type = ParamType::kBool, .unit = "", .description = "include the growth velocity a_g s u in the contact-point velocity", .min = 0, .max = 1, .live = true}, .field = &Params::growth_velocity_in_contacts},
    // The rod-rod contact rule (MODEL.md §3; issue 10, hypothesis 4). Live: nothing is cached
    // from it (the pair filter's reach is d for both), and a change steps the force of a
    // side-by-side pair by about the factor (w/s + 1) at fixed overlap, like a live k_n change.
    {.spec = {.name = "contact_rule", .type = ParamType::kEnum, .unit = "", .description = "rod-rod contact: closest_points (one virtual sphere at the closest points of the two axes, the midpoint of the overlap for near-parallel axes) or sphere_chain (a line of virtual spheres along each axis, each against the other rod's axis, weight 1/2 each way)", .min = 0, .max = 1, .live = true, .choices = {"closest_points", "sphere_chain"}}, .field = &Params::contact_rule},
    {.spec = {.name = "contact_sphere_spacing", .type = ParamType::kReal, .unit = "d", .description = "sphere_chain: the largest spacing of the virtual sphere centres along an axis (n = ceil(2h/spacing) + 1 spheres from cap centre to cap centre); unused by closest_points", .min = 0.05, .max = 1.0, .live = true}, .field = &Params::contact_sphere_spacing},
    // A stiff core under a soft shell (MODEL.md §3; issue 10, hypothesis 6): soft contacts
    // that cannot pass through each other.
    {.spec = {.name = "contact_core_overlap", .type = ParamType::kReal, .unit = "d", .description = "overlap beyond which a stiff core adds k_c (delta - this)^(3/2) to the Hertz force of every rod-rod and rod-wall contact, so soft rods cannot pass through each other; 0: no core", .min = 0.0, .max = 0.9, .live = true}, .field = &Params::contact_core_overlap},
    {.spec = {.name = "contact_core_stiffness", .type = ParamType::kReal, .unit = "mass/(d^0.5 time^2)", .description = "Hertz stiffness k_c of the core (used when contact_core_overlap > 0)", .min = 0.0, .max = 1e12, .min_exclusive = true, .live = true}, .field = &Params::contact_core_stiffness},
    // Drag and inertia (MODEL.md §1, §5).
    {.spec = {.name = "mu", .type = ParamType::kReal, .unit = "1/time", .description = "Stokes drag per unit mass", .min = 0.0, .max = 1e4, .live = true}, .field = &Params::mu},
    {.spec = {.name = "rotational_drag", .type = ParamType::kBool, .unit = "", .description = "apply the rotational drag -mu I omega", .min = 0, .max = 1, .live = true}, .field = &Params::rotational_drag},
    {.spec = {.name = "drag_anisotropy", .type = ParamType::kReal, .unit = "", .description = "ratio r of the local drag across a rod's axis to the drag along it (mu along, r mu across and for rotation: F = -mu m [v + (r - 1) v_perp], tau = -r mu I omega); 1 is the isotropic Stokes drag; Newtonian dynamics only", .min = 0.1, .max = 100.0, .live = true}, .field = &Params::drag_anisotropy},
    {.spec = {.name = "coulomb_substrate_friction", .type = ParamType::kBool, .unit = "", .description = "dry (Coulomb) friction with the substrate instead of the viscous drag: each material point, moving over the substrate at w = v + omega s n + a_g s u, feels -mu w/max(|w|, coulomb_slip_speed) per unit mass (mu is then a force per unit mass [d/time^2]), integrated along the rod; Newtonian dynamics only", .min = 0, .max = 1, .live = true}, .field = &Params::coulomb_substrate_friction},
    {.spec = {.name = "coulomb_slip_speed", .type = ParamType::kReal, .unit = "d/time", .description = "coulomb_substrate_friction: a material point slower than this feels the viscous drag mu/coulomb_slip_speed instead of the full dry friction", .min = 1e-6, .max = 1e3, .live = true}, .field = &Params::coulomb_slip_speed},
    {.spec = {.name = "mass_model", .type = ParamType::kEnum, .unit = "", .description = "mass per rod: line (m = l) or volume (m = (pi/4)(l - 1/3))", .min = 0, .max = 1, .live = false, .choices = {"line", "volume"}}, .field = &Params::mass_model},
    {.spec = {.name = "overdamped", .type = ParamType::kBool, .unit = "", .description = "first-order (overdamped) dynamics: v = F/(mu m), omega = tau/(mu I) with the contact and wall forces, explicit Euler; needs dt well below mu m / (1.5 k_n delta^0.5)", .min = 0, .max = 1, .live = true}, .field = &Params::overdamped},
    {.spec = {.name = "overdamped_mu_floor", .type = ParamType::kReal, .unit = "1/time", .description = "the overdamped mobility uses max(mu, this), so mu = 0 stays finite", .min = 0.0, .max = 1e4, .min_exclusive = true, .live = true}, .field = &Params::overdamped_mu_floor},
    // Integration (MODEL.md §6).
    {.spec = {.name = "dt", .type = ParamType::kReal, .unit = "time", .description = "integration time step", .min = 0.0, .max = 1e-2, .min_exclusive = true, .live = true}, .field = &Params::dt},
    {.spec = {.name = "max_overlap", .type = ParamType::kReal, .unit = "d", .description = "safety bound on any overlap; beyond it the run stops (above 0.5 the rods are more than half inside each other: for soft-contact studies only; axes that cross, delta = 1, always stop)", .min = 0.0, .max = 0.95, .min_exclusive = true, .live = true}, .field = &Params::max_overlap},
    {.spec = {.name = "neighbour_skin", .type = ParamType::kReal, .unit = "d", .description = "Verlet-list skin (performance only; results do not depend on it)", .min = 0.0, .max = 10.0, .min_exclusive = true, .live = true}, .field = &Params::neighbour_skin},
    // The store's row order (rods/spatial_order.hpp): which rows a thread's parts hold. It
    // changes the order of every sum, so the last bits of a trajectory, never its physics.
    {.spec = {.name = "spatial_sort_interval", .type = ParamType::kInt, .unit = "steps", .description = "steps between sorts of the rods' storage by position (z slabs, then x), so each thread's rods and their neighbours are mostly its own; the trajectory is the same for any thread count and across restart, and differs from another interval's only in the rounding of sums; 0: never sort (the rows keep their order: id order in a run that never sorted, the old behaviour)", .min = 0.0, .max = 1e9, .live = true}, .field = &Params::spatial_sort_interval},
    // Initial condition (MODEL.md §7).
    {.spec = {.name = "N0", .type = ParamType::kInt, .unit = "", .description = "number of rods at t = 0", .min = 0.0, .max = 1e6, .live = false}, .field = &Params::N0},
    {.spec = {.name = "seed", .type = ParamType::kInt, .unit = "", .description = "seed of every random draw", .min = 0.0, .max = kMaxSeed, .live = false}, .field = &Params::seed},
    // Observables (MODEL.md §8).
    {.spec = {.name = "sample_interval", .type = ParamType::kReal, .unit = "time", .description = "interval between observable samples", .min = 0.0, .max = 1e6, .min_exclusive = true, .live = true}, .field = &Params::sample_interval},
    {.spec = {.name = "stress_grid_nx", .type = ParamType::kInt, .unit = "", .description = "local stress grid cells across the channel", .min = 1.0, .max = 10000.0, .live = false}, .field = &Params::stress_grid_nx},
    {.spec = {.name = "stress_grid_nz", .type = ParamType::kInt, .unit = "", .description = "local stress grid cells along the channel", .min = 1.0, .max = 10000.0, .live = false}, .field = &Params::stress_grid_nz},
    {.spec = {.name = "profile_bins", .type = ParamType::kInt, .unit = "", .description = "bins of the velocity profile along z", .min = 1.0, .max = 100000.0, .live = false}, .field = &Params::profile_bins},
    // Recording.
    {.spec = {.name = "snapshot_interval", .type = ParamType::kReal, .unit = "time", .description = "interval between recorded rod snapshots (taken at the first sample at or after each multiple; 0: none)", .min = 0.0, .max = 1e9, .live = true}, .field = &Params::snapshot_interval},
    {.spec = {.name = "field_interval", .type = ParamType::kReal, .unit = "time", .description = "interval between recorded stress grids and velocity profiles (at samples, as snapshots; 0: none)", .min = 0.0, .max = 1e9, .live = true}, .field = &Params::field_interval},
    // Execution: not physics.
    {.spec = {.name = "threads", .type = ParamType::kInt, .unit = "", .description = "threads of the force loop (results do not depend on it)", .min = 1.0, .max = 256.0, .live = true}, .field = &Params::threads},
  });
  static_assert(std::tuple_size_v<std::remove_cvref_t<decltype(table)>> == field_count<Params>(),
                "every field of Params needs its row in the parameter table (and no row twice)");
  return table;
}
#pragma GCC diagnostic pop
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
        if constexpr (std::is_enum_v<M>) {
          // An enum's choices are listed in the order of its enumerators.
          return std::string(e.spec.choices[static_cast<std::size_t>(params.*member)]);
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
              params.*member = static_cast<M>(k);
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
  // The overdamped mobility is isotropic (MODEL.md §6): an anisotropic drag there is not built.
  require(!p.overdamped || p.drag_anisotropy == 1.0, "drag_anisotropy",
          format_param_value(p.drag_anisotropy), "1 when overdamped = true",
          "parameter 'drag_anisotropy' = " + format_param_value(p.drag_anisotropy) +
              " needs Newtonian dynamics: the overdamped mobility is isotropic (set "
              "drag_anisotropy = 1 or overdamped = false)");
  require(!p.overdamped || !p.coulomb_substrate_friction, "coulomb_substrate_friction", "true",
          "false when overdamped = true",
          "parameter 'coulomb_substrate_friction' = true needs Newtonian dynamics: the overdamped "
          "mobility is the viscous drag's (set coulomb_substrate_friction = false or overdamped = false)");
  require(!p.coulomb_substrate_friction || p.drag_anisotropy == 1.0, "drag_anisotropy",
          format_param_value(p.drag_anisotropy), "1 when coulomb_substrate_friction = true",
          "parameter 'drag_anisotropy' = " + format_param_value(p.drag_anisotropy) +
              " applies to the viscous drag; with coulomb_substrate_friction = true the friction is "
              "isotropic (set drag_anisotropy = 1 or coulomb_substrate_friction = false)");
  // A core at or beyond the safety bound never acts: the run would stop first.
  require(p.contact_core_overlap == 0.0 || p.contact_core_overlap < p.max_overlap,
          "contact_core_overlap", format_param_value(p.contact_core_overlap),
          "0 or < max_overlap = " + format_param_value(p.max_overlap),
          "parameter 'contact_core_overlap' = " + format_param_value(p.contact_core_overlap) +
              " is not below max_overlap = " + format_param_value(p.max_overlap) +
              ": the run would stop before the core acts (lower it, raise max_overlap, or set 0 "
              "for no core)");
  // With caps excluded a rod of cylinder length below 0 makes no sense; with caps included the
  // shortest rod is a disk, l = d. Birth lengths are ≥ ℓ_m/2 ≥ d, so ℓ0 ≥ 1 suffices.
}

Params params_absent_from_older_files() {
  Params p;
  p.division_kick_tip = 0.0;
  p.division_kick_about_inner_cap = false;
  p.division_kick_room = kUnlimitedKickRoom;
  p.division_spin = 0.0;
  p.division_under_load = false;
  p.growth_arrest_overlap = 0.0;
  p.spatial_sort_interval = 0;  // rows in id order: the trajectory its build would have continued
  p.contact_scales_with_growth = false;  // the contact law's values as they were given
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
