// The step of MODEL.md §6 as a list of phases (DESIGN.md "The engine"):
//   kick–drift–grow → neighbours → forces and second kick → divide → remove → observables.
#include "rods/world.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "growth_division.hpp"
#include "neighbour_list.hpp"
#include "observables.hpp"
#include "rod_shape.hpp"
#include "rods/contact_law.hpp"

namespace rods {

std::int64_t steps_between(double from, double to, double dt) {
  if (!(to > from)) return 0;
  return static_cast<std::int64_t>(std::llround((to - from) / dt));
}

// The contact laws of one step (MODEL.md §3–4), built once from the parameters. Overdamped, the
// normal damping is left out: with velocities F/(μ m) of the previous evaluation it would feed
// each contact force back with a gain 2γ_n δ^{1/2}/μ ≫ 1 and diverge; the substrate drag is the
// dissipation (MODEL.md §6).
struct ContactLaws {
  ContactLaw rod;
  ContactLaw wall;
};

ContactLaws contact_laws(const Params& p) {
  const double gamma_n = p.overdamped ? 0.0 : p.gamma_n;
  return {{p.k_n, gamma_n, p.gamma_t, p.nu_cc, p.alpha}, {p.k_n, gamma_n, p.gamma_t, p.nu_cw, p.alpha}};
}

// Adds the wall time of its scope to one phase of the step's timings.
class PhaseTimer {
 public:
  PhaseTimer(PhaseTimings& timings, PhaseTimings::Phase phase)
      : timings_(timings), phase_(phase), start_(std::chrono::steady_clock::now()) {}
  ~PhaseTimer() {
    timings_.seconds[phase_] +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

 private:
  PhaseTimings& timings_;
  PhaseTimings::Phase phase_;
  std::chrono::steady_clock::time_point start_;
};

// How many rods ahead the force loop prefetches partner data; ~4 covers a memory latency of
// ~100 ns at ~30 ns of work per contact.
constexpr std::size_t kPrefetchAhead = 4;

struct World::Impl {
  Params params;
  WorldState state;
  NeighbourList neighbours;
  std::vector<ContactBody> bodies;       // hot copy, rebuilt in the drift phase
  std::vector<double> growth_factor;     // exp(a_g dt) per rod, for growth_factor_dt
  std::vector<RodContact> pair_contacts;  // per listed pair, see NeighbourList::pair_index
  double growth_factor_dt = -1.0;
  VirialField virial;
  Observables latest;
  std::vector<RodEvent> events;          // of the last step (for the recorder's lineage)
  bool sampled = false;
  bool failed = false;
  std::string failure;
  PhaseTimings timings;

  Impl(const Params& p, WorldState s) : params(p), state(std::move(s)) {
    validate(params);
    const std::string problem = check_state(state, params.Lx);
    if (!problem.empty()) throw std::invalid_argument("invalid state: " + problem);
    refresh_time();
    fill_bodies_at_rest_state();
    neighbours.rebuild_all(bodies, params.neighbour_skin, threads());
  }

  int threads() const { return static_cast<int>(params.threads); }

  void refresh_time() { state.time = state.time_at(state.step, params.dt); }

  // Hot copy of the state itself (velocities as stored), for the initial neighbour build.
  void fill_bodies_at_rest_state() {
    const RodStore& r = state.rods;
    bodies.resize(r.size());
    for (std::size_t i = 0; i < r.size(); ++i) {
      bodies[i] = ContactBody{r.x[i], r.z[i], std::cos(r.theta[i]), std::sin(r.theta[i]),
                              half_length(r.length[i], params.length_includes_caps),
                              r.vx[i], r.vz[i], r.omega[i], r.growth_rate[i],
                              rod_mass(r.length[i], params)};
    }
  }

  void refresh_growth_factors() {
    const RodStore& r = state.rods;
    if (growth_factor_dt != params.dt || growth_factor.size() != r.size()) {
      growth_factor.resize(r.size());
      for (std::size_t i = 0; i < r.size(); ++i) growth_factor[i] = std::exp(r.growth_rate[i] * params.dt);
      growth_factor_dt = params.dt;
    }
  }

  // Phase 1: first half kick with the stored forces, drift, exact exponential growth
  // l ← l e^{a_g dt}; builds the hot copy with the predicted velocities v + dt F_old/m used by
  // the velocity-dependent forces (MODEL.md §6), and each rod's motion bound for the lists.
  void kick_drift_grow() {
    RodStore& r = state.rods;
    const std::size_t n = r.size();
    const double dt = params.dt;
    const double half = 0.5 * dt;
    const bool caps = params.length_includes_caps;
    const bool growth_in_contacts = params.growth_velocity_in_contacts;
    refresh_growth_factors();
    bodies.resize(n);
    // Overdamped (MODEL.md §6): the stored forces are the contact and wall forces only, and the
    // velocities are F/(μ m), τ/(μ I) with them — explicit Euler; there is nothing to predict,
    // so the "half kicks" below become 0 and the velocity used by the contacts is this one.
    const bool overdamped = params.overdamped;
    const double mobility = overdamped ? 1.0 / std::max(params.mu, params.overdamped_mu_floor) : 0.0;
#pragma omp parallel for schedule(static) num_threads(threads())
    for (std::size_t i = 0; i < n; ++i) {
      const double mass = rod_mass(r.length[i], params);
      const double inertia = rod_inertia(mass, r.length[i]);
      const double ax = overdamped ? 0.0 : r.fx[i] / mass;
      const double az = overdamped ? 0.0 : r.fz[i] / mass;
      const double aw = overdamped ? 0.0 : r.torque[i] / inertia;
      const double vx = overdamped ? mobility * r.fx[i] / mass : r.vx[i] + half * ax;
      const double vz = overdamped ? mobility * r.fz[i] / mass : r.vz[i] + half * az;
      const double w = overdamped ? mobility * r.torque[i] / inertia : r.omega[i] + half * aw;
      r.vx[i] = vx;
      r.vz[i] = vz;
      r.omega[i] = w;
      const double dx = dt * vx;
      const double dz = dt * vz;
      const double dtheta = dt * w;
      r.x[i] += dx;
      r.z[i] += dz;
      r.theta[i] += dtheta;
      const double h_old = half_length(r.length[i], caps);
      r.length[i] *= growth_factor[i];
      const double h_new = half_length(r.length[i], caps);
      neighbours.add_motion(i, std::sqrt(dx * dx + dz * dz) + h_old * std::fabs(dtheta) +
                                   std::fabs(h_new - h_old));
      bodies[i] = ContactBody{r.x[i], r.z[i], std::cos(r.theta[i]), std::sin(r.theta[i]), h_new,
                              vx + half * ax, vz + half * az, w + half * aw,
                              growth_in_contacts ? r.growth_rate[i] : 0.0,
                              rod_mass(r.length[i], params)};
    }
  }

  // Phase 3: each pair evaluated once, lower id first (so the force is bitwise antisymmetric);
  // then every rod sums its own contacts in ascending partner id; walls; drag; second kick.
  void forces_and_kick(const ContactLaws& laws, bool record_virial, bool kick = true) {
    RodStore& r = state.rods;
    const std::size_t n = r.size();
    const double half = 0.5 * params.dt;
    const double half_width = 0.5 * params.Lx;
    const double mu = params.mu;
    const bool rotational_drag = params.rotational_drag;
    const bool overdamped = params.overdamped;
    const ContactLaw& rod_law = laws.rod;
    const ContactLaw& wall_law = laws.wall;
    if (record_virial) virial.resize(n);
    double max_overlap = 0.0;
    std::int64_t crossings = 0;
    int non_finite = 0;
    // (a) Each pair once, lower index (= lower id) first, into its pair slot.
    neighbours.refresh_pair_index(threads());
    pair_contacts.resize(neighbours.pair_count());
#pragma omp parallel for schedule(static) num_threads(threads()) \
    reduction(max : max_overlap) reduction(+ : crossings)
    for (std::size_t i = 0; i < n; ++i) {
      const ContactBody& bi = bodies[i];
      const std::int32_t* partners = neighbours.partners(i);
      const std::int32_t count = neighbours.partner_count(i);
      // Storage is in id order, so partners are scattered in memory: fetch the partners of a
      // rod a few iterations ahead while this one computes (hides the cache misses that
      // dominate at 10⁴–10⁵ rods; no effect on results).
      if (i + kPrefetchAhead < n) {
        const std::int32_t* ahead = neighbours.partners(i + kPrefetchAhead);
        for (std::int32_t k = 0; k < neighbours.partner_count(i + kPrefetchAhead); ++k) {
          __builtin_prefetch(&bodies[static_cast<std::size_t>(ahead[k])]);
        }
      }
      const std::int32_t* pair = neighbours.pair_index(i);
      for (std::int32_t k = neighbours.first_above(i); k < count; ++k) {
        const RodContact c = rod_contact(bi, bodies[static_cast<std::size_t>(partners[k])], rod_law);
        pair_contacts[static_cast<std::size_t>(pair[k])] = c;
        if (!c.touching) continue;
        max_overlap = std::max(max_overlap, c.overlap);
        if (c.crossing) crossings += 1;
      }
    }
    // (b) Each rod sums its contacts in ascending partner id (−F where the partner is lower),
    // then walls, drag and the second half kick.
#pragma omp parallel for schedule(static) num_threads(threads()) \
    reduction(max : max_overlap) reduction(+ : non_finite)
    for (std::size_t i = 0; i < n; ++i) {
      const ContactBody& bi = bodies[i];
      const Vec2 ri{bi.x, bi.z};
      Vec2 force;
      double torque = 0.0;
      double wxx = 0.0, wxz = 0.0, wzx = 0.0, wzz = 0.0;
      const std::int32_t* partners = neighbours.partners(i);
      const std::int32_t* pair = neighbours.pair_index(i);
      const std::int32_t count = neighbours.partner_count(i);
      for (std::int32_t k = 0; k < count; ++k) {
        const auto j = static_cast<std::size_t>(partners[k]);
        const bool i_is_low = i < j;
        const RodContact& c = pair_contacts[static_cast<std::size_t>(pair[k])];
        if (!c.touching) continue;
        const Vec2 f = i_is_low ? c.force : -c.force;
        const Vec2 arm = c.point - ri;
        force = force + f;
        torque += cross(arm, f);
        if (record_virial) {
          wxx += arm.x * f.x;
          wxz += arm.x * f.z;
          wzx += arm.z * f.x;
          wzz += arm.z * f.z;
        }
      }
      double wall_fx = 0.0;
      const int caps = bi.h > 0.0 ? 2 : 1;
      for (int cap = 0; cap < caps; ++cap) {
        const double s = cap == 0 ? bi.h : -bi.h;
        const WallContact w = wall_contact(bi, s, half_width, wall_law);
        if (!w.touching) continue;
        force = force + w.force;
        torque += cross(w.point - ri, w.force);
        wall_fx += w.force.x;
        max_overlap = std::max(max_overlap, w.overlap);
      }
      // Drag F = −μ m v, τ = −μ I ω at the predicted velocities (MODEL.md §5); overdamped, the
      // drag is the mobility of the next drift instead.
      const double inertia = rod_inertia(bi.mass, r.length[i]);
      if (!overdamped) {
        force = force + (-mu * bi.mass) * Vec2{bi.vx, bi.vz};
        if (rotational_drag) torque += -mu * inertia * bi.omega;
      }
      r.fx[i] = force.x;
      r.fz[i] = force.z;
      r.torque[i] = torque;
      if (kick && !overdamped) {
        r.vx[i] += half * force.x / bi.mass;
        r.vz[i] += half * force.z / bi.mass;
        r.omega[i] += half * torque / inertia;
      }
      if (!std::isfinite(r.vx[i]) || !std::isfinite(r.vz[i]) || !std::isfinite(r.omega[i]) ||
          !std::isfinite(r.x[i]) || !std::isfinite(r.z[i]) || !std::isfinite(r.theta[i])) {
        non_finite += 1;
      }
      if (record_virial) {
        virial.x[i] = bi.x;
        virial.z[i] = bi.z;
        virial.xx[i] = wxx;
        virial.xz[i] = wxz;
        virial.zx[i] = wzx;
        virial.zz[i] = wzz;
        virial.wall_fx[i] = wall_fx;
      }
    }
    state.crossing_contacts += crossings;
    latest_max_overlap = max_overlap;
    if (non_finite > 0 || max_overlap > params.max_overlap) fail_with_details(non_finite > 0);
  }
  double latest_max_overlap = 0.0;

  [[noreturn]] void fail_with_details(bool non_finite) {
    std::ostringstream msg;
    msg << "step " << state.step + 1 << ": ";
    const RodStore& r = state.rods;
    if (non_finite) {
      msg << "non-finite position or velocity for rod id(s)";
      int listed = 0;
      for (std::size_t i = 0; i < r.size() && listed < 8; ++i) {
        if (!std::isfinite(r.vx[i] + r.vz[i] + r.omega[i] + r.x[i] + r.z[i] + r.theta[i])) {
          msg << " " << r.id[i];
          ++listed;
        }
      }
    } else {
      msg << "overlap " << latest_max_overlap << " d exceeds max_overlap = " << params.max_overlap
          << " between";
      const ContactLaw law = contact_laws(params).rod;
      int listed = 0;
      for (std::size_t i = 0; i < r.size() && listed < 4; ++i) {
        for (std::int32_t k = 0; k < neighbours.partner_count(i); ++k) {
          const auto j = static_cast<std::size_t>(neighbours.partners(i)[k]);
          if (j <= i) continue;
          const RodContact c = rod_contact(bodies[i], bodies[j], law);
          if (c.touching && c.overlap > params.max_overlap) {
            msg << " rods " << r.id[i] << " and " << r.id[j] << " (delta " << c.overlap << ")";
            ++listed;
          }
        }
        for (double s : {bodies[i].h, -bodies[i].h}) {
          const WallContact w = wall_contact(bodies[i], s, 0.5 * params.Lx, law);
          if (w.touching && w.overlap > params.max_overlap) {
            msg << " rod " << r.id[i] << " and a side wall (delta " << w.overlap << ")";
            ++listed;
          }
        }
      }
      msg << "; the time step is too large for these forces (decrease dt) or k_n too small";
    }
    failed = true;
    failure = msg.str();
    throw SimulationError(failure);
  }

  // The axes of every rod a turned daughter of rod i could reach: within d + 2h_i of its axis
  // (a daughter's tip moves by less than her length 2h < 2h_i). Found by a scan of the store, not
  // from the neighbour lists, so the set does not depend on the lists' history; divisions are
  // rare (a ln2 N dt per step), so this costs less than a hundredth of the force loop.
  void reachable_segments(std::size_t i, std::vector<Segment>& out) const {
    const RodStore& r = state.rods;
    const bool caps = params.length_includes_caps;
    auto segment = [&](std::size_t k) {
      return Segment{{r.x[k], r.z[k]}, {std::cos(r.theta[k]), std::sin(r.theta[k])},
                     half_length(r.length[k], caps)};
    };
    out.clear();
    const Segment own = segment(i);
    const double reach = 1.0 + 2.0 * own.half_length;
    for (std::size_t k = 0; k < r.size(); ++k) {
      if (k == i) continue;
      const double span = own.half_length + half_length(r.length[k], caps) + reach;
      if (std::fabs(r.x[k] - own.centre.x) > span || std::fabs(r.z[k] - own.centre.z) > span) continue;
      const Segment other = segment(k);
      if (closest_points(own, other).distance2 < reach * reach) out.push_back(other);
    }
  }

  // Phases 4 and 5: division, then outflow, in one compaction that keeps the store sorted by
  // id (survivors in order, daughters appended with fresh ids in parent order).
  void divide_and_remove() {
    RodStore& r = state.rods;
    const std::size_t n = r.size();
    const double L = 0.5 * params.Lz;
    std::vector<std::size_t> dividing;
    bool any_exit = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (r.length[i] >= r.division_length[i]) dividing.push_back(i);
      else if (std::fabs(r.z[i]) > L) any_exit = true;
    }
    if (dividing.empty() && !any_exit) return;
    const double t_new = state.time;
    std::vector<Rod> daughters;
    daughters.reserve(2 * dividing.size());
    std::vector<Segment> reachable;  // the rods a kicked daughter could reach
    for (std::size_t i : dividing) {
      events.push_back({r.id[i], r.parent_id[i], r.birth_time[i], RodEvent::kDivided});
      if (division_kick_is_limited(params)) reachable_segments(i, reachable);
      const auto pair = divide(r.get(i), params, state.next_id, t_new, reachable);
      state.next_id += 2;
      daughters.push_back(pair[0]);
      daughters.push_back(pair[1]);
      state.divisions += 1;
    }
    auto exits = [&](double z) {
      if (z > L) { state.exits_high += 1; return true; }
      if (z < -L) { state.exits_low += 1; return true; }
      return false;
    };
    std::vector<std::int32_t> new_index(n, -1), first(n, -1), second(n, -1);
    std::vector<std::size_t> survivors;
    survivors.reserve(n);
    auto exit_fate = [&](double z) { return z > 0 ? RodEvent::kExitedHigh : RodEvent::kExitedLow; };
    std::size_t d = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (d < dividing.size() && dividing[d] == i) { ++d; continue; }
      if (exits(r.z[i])) {
        events.push_back({r.id[i], r.parent_id[i], r.birth_time[i], exit_fate(r.z[i])});
        continue;
      }
      new_index[i] = static_cast<std::int32_t>(survivors.size());
      survivors.push_back(i);
    }
    RodStore born;
    std::vector<std::size_t> born_parent;
    for (std::size_t k = 0; k < dividing.size(); ++k) {
      for (int side = 0; side < 2; ++side) {
        const Rod& child = daughters[2 * k + static_cast<std::size_t>(side)];
        if (exits(child.z)) {
          events.push_back({child.id, child.parent_id, child.birth_time, exit_fate(child.z)});
          continue;
        }
        (side == 0 ? first : second)[dividing[k]] =
            static_cast<std::int32_t>(survivors.size() + born.size());
        born.push_back(child);
        born_parent.push_back(dividing[k]);
      }
    }
    RodStore out;
    out.gather(r, survivors, born);
    r = std::move(out);
    std::vector<double> factor(r.size());
    for (std::size_t k = 0; k < survivors.size(); ++k) factor[k] = growth_factor[survivors[k]];
    for (std::size_t k = 0; k < born.size(); ++k) {
      factor[survivors.size() + k] = std::exp(born.growth_rate[k] * params.dt);
    }
    growth_factor.swap(factor);
    if (virial.x.size() == n) {
      // The parent's contacts were evaluated before it divided: each daughter carries half of
      // its virial, so the sum over the channel is unchanged.
      VirialField kept;
      kept.resize(r.size());
      auto carry = [&](std::size_t to, std::size_t from, double share) {
        kept.x[to] = virial.x[from];
        kept.z[to] = virial.z[from];
        kept.xx[to] = share * virial.xx[from];
        kept.xz[to] = share * virial.xz[from];
        kept.zx[to] = share * virial.zx[from];
        kept.zz[to] = share * virial.zz[from];
        kept.wall_fx[to] = share * virial.wall_fx[from];
      };
      for (std::size_t k = 0; k < survivors.size(); ++k) carry(k, survivors[k], 1.0);
      for (std::size_t k = 0; k < born.size(); ++k) carry(survivors.size() + k, born_parent[k], 0.5);
      virial = std::move(kept);
    }
    neighbours.remap(new_index, first, second, r.size());
  }

  // Phase 5: the observables of MODEL.md §8 on the sampling interval.
  void sample_observables() {
    accumulate_stress(params, virial, latest);
    latest.max_overlap = latest_max_overlap;
    compute_state_observables(params, state, latest);
    state.next_sample_index += 1;
  }

  // One step of MODEL.md §6: the phase list, each phase timed.
  void step() {
    if (failed) throw SimulationError("the run stopped at an earlier error: " + failure);
    const double t_after = state.time_at(state.step + 1, params.dt);
    const bool sample = t_after + 0.5 * params.dt >= state.next_sample_time(params.sample_interval);
    const std::size_t n_before = state.rods.size();
    const ContactLaws laws = contact_laws(params);
    events.clear();
    { PhaseTimer timer(timings, PhaseTimings::kKickDrift); kick_drift_grow(); }
    { PhaseTimer timer(timings, PhaseTimings::kNeighbours); update_neighbours(); }
    { PhaseTimer timer(timings, PhaseTimings::kForces); forces_and_kick(laws, sample); }
    state.step += 1;
    refresh_time();
    { PhaseTimer timer(timings, PhaseTimings::kDivisionOutflow); divide_and_remove(); }
    sampled = sample;
    if (sample) { PhaseTimer timer(timings, PhaseTimings::kObservables); sample_observables(); }
    timings.steps += 1;
    timings.rod_steps += static_cast<std::int64_t>(n_before);
  }

  // Phase 2: the Verlet lists, rebuilt per rod where its motion bound reached skin/2.
  void update_neighbours() {
    timings.neighbour_rebuilds +=
        static_cast<std::int64_t>(neighbours.update(bodies, params.neighbour_skin, threads()));
  }
};

World::World(const Params& params) : impl_(std::make_unique<Impl>(params, initial_state(params))) {}
World::World(const Params& params, WorldState state)
    : impl_(std::make_unique<Impl>(params, std::move(state))) {}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

void World::step() { impl_->step(); }
void World::run_steps(std::int64_t n) {
  for (std::int64_t k = 0; k < n; ++k) impl_->step();
}
void World::run_until(double t_end) {
  while (impl_->state.time + 0.5 * impl_->params.dt < t_end) impl_->step();
}

void World::evaluate_forces() {
  impl_->fill_bodies_at_rest_state();
  impl_->forces_and_kick(contact_laws(impl_->params), /*record_virial=*/false, /*kick=*/false);
}

const Params& World::params() const { return impl_->params; }

void World::set_params(const Params& next) {
  validate(next);
  for (const std::string& name : changed_params(impl_->params, next)) {
    const ParamSpec* spec = find_param_spec(name);
    if (spec != nullptr && !spec->live) {
      throw ParamError(name, format_param_value(get_param(next, name)), "not settable at run time",
                       "parameter '" + name + "' cannot change while the colony runs; set it in "
                       "the config of a new run");
    }
  }
  Impl& m = *impl_;
  WorldState& s = m.state;
  if (next.dt != m.params.dt) {  // time stays continuous: move the origin to now
    s.time_origin = s.time;
    s.time_origin_step = s.step;
  }
  if (next.sample_interval != m.params.sample_interval) {
    // The next sample comes one new interval after the last one taken.
    s.sample_origin += static_cast<double>(s.next_sample_index - 1) * m.params.sample_interval;
    s.next_sample_index = 1;
  }
  const bool skin_changed = next.neighbour_skin != m.params.neighbour_skin;
  m.params = next;
  m.refresh_time();
  if (skin_changed) {
    m.fill_bodies_at_rest_state();
    m.neighbours.rebuild_all(m.bodies, m.params.neighbour_skin, m.threads());
  }
}

const WorldState& World::state() const { return impl_->state; }
std::uint64_t World::state_hash() const { return rods::state_hash(impl_->state); }
const Observables& World::observables() const { return impl_->latest; }
bool World::sampled_last_step() const { return impl_->sampled; }
RodVirial World::rod_virial() const {
  const VirialField& v = impl_->virial;
  if (!impl_->sampled || v.xx.size() != impl_->state.rods.size()) return {};
  return {v.xx, v.xz, v.zx, v.zz};
}
const std::vector<RodEvent>& World::last_step_events() const { return impl_->events; }
const PhaseTimings& World::timings() const { return impl_->timings; }

}  // namespace rods
