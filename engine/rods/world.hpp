// The colony and its step (MODEL.md §§1–8). One World is owned by one thread; the force loop
// inside `step` may use several (Params::threads) and gives bit-identical results for any count.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "rods/observables.hpp"
#include "rods/params.hpp"
#include "rods/world_state.hpp"

namespace rods {

// The run cannot go on: a non-finite value or an overlap beyond the safety bound (MODEL.md §6).
// The message names the rods and the step. The state is left part-way through the failed step
// (positions drifted, forces half applied): it is not a state to continue or checkpoint, and the
// World refuses further steps; the last checkpoint (written before the step) stays valid.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Wall-clock seconds spent per phase since construction (for the benchmark and status).
struct PhaseTimings {
  enum Phase { kKickDrift, kNeighbours, kForces, kDivisionOutflow, kObservables, kCount };
  static constexpr std::array<const char*, kCount> kNames = {
      "kick+drift+grow", "neighbours", "forces+kick", "division+outflow", "observables"};
  std::array<double, kCount> seconds{};
  std::int64_t steps = 0;
  std::int64_t rod_steps = 0;
  std::int64_t neighbour_rebuilds = 0;   // rods whose list was rebuilt
  std::int64_t candidates = 0;           // listed (rod, partner) entries the force phase examined
  std::int64_t contacts = 0;             // of those, touching (each pair counted from both rods)
  std::int64_t team_steps = 0;           // steps run on the worker team (two or more threads)
};

// A rod that left the colony in a step: it divided, or its centre crossed an open end (MODEL.md
// §2, §4). Daughters that lie beyond an end at birth leave in the step they are born in.
struct RodEvent {
  enum Fate : std::int8_t { kDivided = 1, kExitedLow = 2, kExitedHigh = 3 };
  std::int64_t id = 0;
  std::int64_t parent_id = -1;
  double birth_time = 0.0;   // [time]
  Fate fate = kDivided;
};

// Per-rod virial W_i = Σ_{c of i} r^{ic} ⊗ F^{ic} of rod–rod contacts (MODEL.md §8) in storage
// order [mass d²/time²]: the paper stress of a region 𝒱 is Σ_{i∈𝒱} W_i / (2𝒱). A dividing
// rod's virial is shared equally by its daughters.
struct RodVirial {
  std::span<const double> xx, xz, zx, zz;
};

class World {
 public:
  // The initial condition of MODEL.md §7, drawn from params.seed.
  explicit World(const Params& params);
  // A given state (a checkpoint, or a test's arrangement). Throws std::invalid_argument when
  // check_state fails or params do not validate.
  World(const Params& params, WorldState state);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // One step: kick–drift–grow, neighbours, forces and second kick, division, outflow,
  // observables when due. Throws SimulationError when the step fails; the World then refuses
  // further steps (the last checkpoint is the state to go back to).
  void step();
  void run_steps(std::int64_t n);
  // Steps while time + dt/2 < t_end, i.e. to the step boundary nearest t_end.
  void run_until(double t_end);

  // Sets the stored forces to F(x, v) of the current state. A state built by hand with non-zero
  // velocities or overlaps needs this before its first step (velocity Verlet's first half kick
  // uses the stored forces); the initial condition and checkpoints already carry theirs.
  void evaluate_forces();

  const Params& params() const;
  // Swaps in new parameters at this step boundary. Throws ParamError when they do not validate
  // or when a parameter that cannot change at run time (ParamSpec::live == false) differs.
  void set_params(const Params& params);

  const WorldState& state() const;
  std::uint64_t state_hash() const;

  // The latest sample (taken at the end of a step where one was due).
  const Observables& observables() const;
  // True when the last step took a sample.
  bool sampled_last_step() const;
  // The per-rod virial of the last step when it took a sample (one entry per rod of state()),
  // else empty spans. For the recorder's snapshots; the engine keeps it only on sampling steps.
  RodVirial rod_virial() const;
  // The rods that divided or left in the last step, in the order the step handled them
  // (dividing parents by id, then exits by id, then daughters beyond an end at birth).
  const std::vector<RodEvent>& last_step_events() const;

  const PhaseTimings& timings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Number of steps from `from` to the step boundary nearest `to` at time step dt.
std::int64_t steps_between(double from, double to, double dt);

}  // namespace rods
