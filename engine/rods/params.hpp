// Every parameter and switch of MODEL.md, with unit, default and allowed range, in one place.
//
// `Params` is a plain value. It is validated at every boundary where it enters (TOML file,
// protocol `set`, checkpoint load) by `validate`, and the engine only ever holds validated values:
// a change at run time builds a new Params and swaps it in at a step boundary (DESIGN.md).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace rods {

// Mass model of MODEL.md §1: mass per unit length ρ_l = 1 (line), or the volume of a 3-D
// spherocylinder of unit density, m = (π/4)(l − 1/3).
enum class MassModel { kLine, kVolume };

// Rod–rod contact rule of MODEL.md §3: one virtual sphere at the closest points of the two axes
// (with the midpoint rule for near-parallel axes), or a line of virtual spheres along each axis,
// each against the other rod's axis (issue 10, hypothesis 4).
enum class ContactRule { kClosestPoints, kSphereChain };

struct Params {
  // Channel (MODEL.md §1). x ∈ [−Lx/2, Lx/2] between side walls, z ∈ [−Lz/2, Lz/2], open ends.
  double Lx = 55.0;                   // channel width [d]
  double Lz = 55.0;                   // channel length, L_z = 2L [d]
  bool length_includes_caps = true;   // l is tip to tip (true) or the cylinder length (false)

  // Growth and division (MODEL.md §2).
  double a = 1.0;                     // mean growth rate [1/time]
  double ell0 = 4.0;                  // mean birth length ℓ0 [d]; mean division length is 2ℓ0
  double growth_rate_cv = 0.1;        // coefficient of variation of a_g [1]
  double division_length_cv = 0.2;    // coefficient of variation of ℓ_m [1]
  double growth_arrest_overlap = 0.0; // a rod whose deepest overlap δ reaches this stops growing:
                                      // its rate is a_g max(0, 1 − δ/this); 0: off [d]
  double division_kick = 0.0;         // half-width ε of the uniform angular kick at division [rad]
  double division_kick_tip = 0.1;     // unless division_kick is set: half-width η of the sideways
                                      // move of a daughter's outer tip (ε = asin(η/2h)) [d]
  bool division_kick_about_inner_cap = true;   // rotate each daughter about its inner cap centre
                                               // (daughters cannot overlap) instead of its centre
  double division_kick_room = 1.0;    // extra overlap a kicked daughter may make with the rods
                                      // touching her parent; 1 (a full diameter): unlimited [d]
  double division_spin = 0.0;         // half-width of the uniform angular-velocity kick [1/time]
  bool division_under_load = false;   // daughters are born pressed together at the overlap whose
                                      // Hertz force carries the parent's axial load (MODEL.md §2)

  // Contacts (MODEL.md §3, §4).
  double k_n = 2e6;                   // Hertz stiffness [mass/(d^(1/2) time²)]
  double gamma_n = 220.0;             // normal damping [1/(time d^α)]
  double gamma_t = 220.0;             // tangential damping [1/(time d^(1/2))]
  double nu_cc = 0.0;                 // rod–rod Coulomb friction coefficient [1]
  double nu_cw = 0.0;                 // rod–wall Coulomb friction coefficient [1]
  double alpha = 0.5;                 // exponent of δ in the normal damping term [1]
  // The contact law's rates per unit growth: k_n, k_c ∝ a², γ_n, γ_t ∝ a (values are for a = 1).
  bool contact_scales_with_growth = true;
  bool growth_velocity_in_contacts = true;  // include a_g s u in the contact-point velocity
  ContactRule contact_rule = ContactRule::kClosestPoints;  // rod–rod contact rule
  double contact_sphere_spacing = 0.25;  // sphere_chain: largest gap between sphere centres [d]
  double contact_core_overlap = 0.0;  // overlap δ_c where a stiff core takes over; 0: no core [d]
  double contact_core_stiffness = 2e6;  // Hertz stiffness k_c of the core, added beyond δ_c

  // Drag and inertia (MODEL.md §1, §5).
  double mu = 0.1;                    // Stokes drag per unit mass [1/time]
  bool rotational_drag = true;        // τ = −μ I ω on (true) or off
  double drag_anisotropy = 1.0;       // local drag across the axis / along it (1: isotropic) [1]
  bool coulomb_substrate_friction = false;  // dry friction −μ ŵ per unit mass instead of −μ v
  double coulomb_slip_speed = 0.05;   // below it the dry friction is regularized viscous [d/time]
  MassModel mass_model = MassModel::kLine;
  bool overdamped = false;            // first-order dynamics v = F/(μ m), ω = τ/(μ I) (MODEL.md §6)
  double overdamped_mu_floor = 0.01;  // overdamped mobility uses max(μ, this) [1/time]

  // Integration (MODEL.md §6).
  double dt = 2e-4;                   // time step [time]
  double max_overlap = 0.3;           // safety bound on any overlap δ; beyond it the run stops [d]
  double neighbour_skin = 0.5;        // Verlet-list skin (our choice, see neighbour_list.hpp) [d]
  std::int64_t spatial_sort_interval = 500;  // steps between spatial sorts of the store; 0: id order

  // Initial condition (MODEL.md §7).
  std::int64_t N0 = 10;               // number of rods at t = 0
  std::int64_t seed = 1;              // key of every random draw

  // Observables (MODEL.md §8).
  double sample_interval = 0.1;       // Δt_s between observable samples [time]
  std::int64_t stress_grid_nx = 10;   // local stress grid cells across x
  std::int64_t stress_grid_nz = 10;   // local stress grid cells along z
  std::int64_t profile_bins = 55;     // bins of the velocity profile along z

  // Recording (DESIGN.md "Files a run writes"). Snapshots and fields are taken on the first
  // observable sample at or after each multiple of their interval; 0 turns them off.
  double snapshot_interval = 1.0;     // between particles/rods snapshots [time]
  double field_interval = 1.0;        // between stress-grid and velocity-profile records [time]

  // Execution: not physics. Results are bit-identical for any value.
  std::int64_t threads = 1;           // threads of the force loop
};

// division_kick_room at or above this leaves the kick unlimited (the behaviour before the limit).
inline constexpr double kUnlimitedKickRoom = 1.0;

// A parameter value as it crosses a boundary (TOML, protocol, journal).
using ParamValue = std::variant<bool, std::int64_t, double, std::string>;

enum class ParamType { kBool, kInt, kReal, kEnum };

struct ParamSpec {
  std::string_view name;
  ParamType type;
  std::string_view unit;
  std::string_view description;
  double min;            // allowed range, inclusive unless the flag says otherwise
  double max;
  bool min_exclusive;
  bool live;             // may change while the colony runs
  std::vector<std::string_view> choices;  // for kEnum
};

// A rejected parameter: names the key, the value and what is allowed.
class ParamError : public std::runtime_error {
 public:
  ParamError(std::string key, std::string value, std::string allowed, std::string message)
      : std::runtime_error(std::move(message)),
        key_(std::move(key)), value_(std::move(value)), allowed_(std::move(allowed)) {}
  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& allowed() const { return allowed_; }

 private:
  std::string key_, value_, allowed_;
};

const std::vector<ParamSpec>& param_specs();
const ParamSpec* find_param_spec(std::string_view name);

// Allowed range or choices of a parameter, for messages ("(0, 0.01]", "line | volume").
std::string allowed_text(const ParamSpec& spec);
std::string format_param_value(const ParamValue& value);

ParamValue get_param(const Params& params, std::string_view name);
// Sets one field; converts an integer to a real where the field is real; checks the field's own
// range. Throws ParamError naming the key, the value and the allowed range.
void set_param(Params& params, std::string_view name, const ParamValue& value);

// The defaults, except that every parameter added after the first release takes the value
// that reproduces the behaviour from before it existed (the division noise switches: off). A
// checkpoint that lacks a parameter loads it from here.
Params params_absent_from_older_files();

// Checks every field and the constraints between fields. Throws ParamError.
void validate(const Params& params);

// Names of the fields that differ between two Params.
std::vector<std::string> changed_params(const Params& before, const Params& after);

// TOML: flat keys, one per parameter, named as in `param_specs()`. Unknown keys, wrong types and
// out-of-range values are errors naming the key, the value and the allowed range.
Params params_from_toml(std::string_view text, std::string_view source_name);
// A config file must be a regular file of at most kMaxConfigBytes (a full config is ~5 KB).
inline constexpr std::size_t kMaxConfigBytes = 1 << 20;
Params params_from_toml_file(const std::string& path);
std::string params_to_toml(const Params& params);

}  // namespace rods
