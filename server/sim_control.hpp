// The boundary between the protocol side of rodd (sessions, the request handler) and the
// simulation thread that owns the World (sim_runner.hpp). Sessions never touch the World: they
// read immutable snapshots the simulation thread publishes, and hand it commands that it applies
// at a step boundary. A stub implementation drives the handler in tests and in the fuzzer.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "rods/observables.hpp"
#include "rods/params.hpp"
#include "rods/proto/error.hpp"
#include "rods/proto/json.hpp"

namespace rods::server {

using proto::Json;
using proto::RpcError;

// What the run looked like at one step boundary; published by the simulation thread after every
// observables sample and after every command it applied. Never changed once published.
struct Snapshot {
  std::int64_t step = 0;              // completed steps at the boundary
  double time = 0.0;                  // [time]
  std::string state = "paused";       // running | paused | stopped
  std::string stop_reason;            // why it stopped; "" unless state == "stopped"
  std::string state_hash;             // of the state at this boundary, 16 hex digits
  std::int64_t n_rods = 0;
  double rod_steps_per_s = 0.0;       // over the last wall-clock second; 0 while paused
  Params params;                      // in force at this boundary
  // The latest observables sample (its own step and time); null before the first sample of
  // this process.
  std::shared_ptr<const Observables> sample;
  bool is_sample = false;             // published right after the sample was taken
};

// One timed or immediate parameter change as a command carries it.
struct TimedSet {
  std::string name;
  ParamValue value;
  std::optional<std::int64_t> at_step;
  std::optional<double> at_time;
};

// A command for the simulation thread; applied at a step boundary.
struct Command {
  enum class Kind {
    kSet, kPause, kResume, kAdvance, kRunUntil, kCheckpoint,
    kScheduleAdd, kScheduleList, kScheduleClear, kShutdown,
  };
  Kind kind = Kind::kPause;
  std::vector<TimedSet> items;  // kSet: one; kScheduleAdd: all of them
  double duration = 0.0;        // kAdvance [time]
  double until = 0.0;           // kRunUntil [time]
  bool wait = true;             // kAdvance, kRunUntil: reply when the target is reached
  bool checkpoint = true;       // kShutdown
};

// A reply: the result object, or an error (its id is filled in by the session).
using Outcome = std::variant<Json, RpcError>;
// Called exactly once per command, from whichever thread finished it.
using Completion = std::function<void(Outcome)>;

class SimControl {
 public:
  virtual ~SimControl() = default;
  // The latest published snapshot; never null.
  virtual std::shared_ptr<const Snapshot> snapshot() const = 0;
  // Queues a command; `done` is called once it took effect (or was refused).
  virtual void submit(Command command, Completion done) = 0;
};

}  // namespace rods::server
