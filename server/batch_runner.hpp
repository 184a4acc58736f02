// Batch mode of rodd: run the colony to a simulation time, with progress lines, autosaves,
// timed parameter changes, signals and a wall-time limit, then print the state hash. The
// daemon's simulation thread drives the World the same way.
//
// At each step boundary, in this order: stop if --until is reached; apply the changes due
// (schedule.hpp); on SIGTERM/SIGINT or at the wall-time limit, checkpoint and stop; on SIGUSR1
// or when an autosave is due, checkpoint and go on; then step. A checkpoint taken at a boundary
// therefore continues exactly like the uninterrupted run from that boundary.
#pragma once

#include <chrono>
#include <cstdint>
#include <ostream>

#include "autosaver.hpp"
#include "rods/recorder.hpp"
#include "rods/world.hpp"
#include "schedule.hpp"

namespace rods::server {

struct BatchOptions {
  double until = 0.0;               // simulation time to reach [time]
  double progress_every_s = 5.0;    // wall-clock seconds between progress lines
  double autosave_every = 0.0;      // simulation time between autosaves; 0: none [time]
  // Stop with a checkpoint (exit 75) once this much wall time has passed since `started`;
  // 0: no limit. The limit already has the margin for the last checkpoint taken off. [s]
  double stop_after_s = 0.0;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  Autosaver* autosaver = nullptr;   // none: no data directory, checkpoints are skipped
  // Fed after every step; flushed durably before every checkpoint (whose extensions then carry
  // its cursor), so a checkpoint never covers a row the record lacks; closed at the end. When
  // recording fails the run stops with 73 without a new checkpoint: a restart from the last one
  // continues a seamless record. None: nothing is recorded.
  Recorder* recorder = nullptr;
  Schedule schedule;                // pending parameter changes
  std::int64_t start_step = -1;     // the step of the checkpoint the run resumed from
};

// Returns a sysexits code: 0 when --until was reached or a stop signal was handled, 75 at the
// wall-time limit, 70 when the simulation stopped on an error, 73 when the final checkpoint
// could not be written, 78 when a scheduled change is rejected. Prints `state_hash=<hex>` as the
// last line of `result_out` when --until was reached (and on a simulation error).
int run_batch(World& world, BatchOptions options, std::ostream& result_out);

}  // namespace rods::server
