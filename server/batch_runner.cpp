#include "batch_runner.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <csignal>
#include <limits>

#include "exit_codes.hpp"
#include "signals.hpp"

namespace rods::server {
namespace {

using clock = std::chrono::steady_clock;

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const auto s = static_cast<long long>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}h{:02d}m", s / 3600, static_cast<int>((s % 3600) / 60));
  if (s >= 60) return fmt::format("{}m{:02d}s", s / 60, static_cast<int>(s % 60));
  return fmt::format("{}s", s);
}

// The first autosave time after the boundary at `time`: autosaves fall on multiples of the
// interval, so a restarted run keeps the same rhythm.
double next_autosave_after(double time, double dt, double every) {
  if (!(every > 0)) return std::numeric_limits<double>::infinity();
  return (std::floor((time + 0.5 * dt) / every) + 1.0) * every;
}

// One accepted command for the record's journal, as a JSON object.
std::string journal_line(const std::string& set_text) {
  std::string escaped;
  for (char c : set_text) {
    if (c == '"' || c == '\\') escaped += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) escaped += c;
  }
  return "{\"command\":\"set\",\"source\":\"--set\",\"text\":\"" + escaped + "\"}";
}

// Closes the record at the end of the run and says what it cost. Throws RecorderError.
void close_record(Recorder* recorder) {
  if (recorder == nullptr) return;
  recorder->close();
  const Recorder::Stats& r = recorder->stats();
  spdlog::info("recorded {} samples, {} snapshots, {} fields, {} lineage rows, {} commands in {} "
               "({} blocks, {:.2f} s in the recorder)", r.samples, r.snapshots, r.fields,
               r.lineage_rows, r.commands, recorder->path(), r.blocks, r.seconds);
}

int run_batch_steps(World& world, BatchOptions options, std::ostream& result_out) {
  const auto start = clock::now();
  auto last_report = start;
  const double t_start = world.state().time;
  std::int64_t rod_steps_at_report = world.timings().rod_steps;
  double next_autosave =
      next_autosave_after(world.state().time, world.params().dt, options.autosave_every);

  // A copy of the state at this boundary goes to the writer; the run goes on at once.
  auto checkpoint = [&](const char* reason) {
    if (options.autosaver == nullptr) {
      spdlog::warn("no --data-dir: {} checkpoint at step {} skipped", reason, world.state().step);
      return;
    }
    if (options.recorder != nullptr) options.recorder->flush(/*durable=*/true);
    const auto t0 = clock::now();
    Checkpoint ckpt = options.autosaver->recycled();
    ckpt.params = world.params();
    ckpt.state = world.state();  // the copy: the only time the run waits for a checkpoint
    ckpt.extensions.clear();
    ckpt.extensions[kScheduleExtension] = encode_schedule(options.schedule);
    if (options.recorder != nullptr) ckpt.extensions[kRecorderExtension] = options.recorder->cursor();
    const double copy_ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
    options.autosaver->submit(std::move(ckpt), reason, copy_ms);
  };
  // The final checkpoint of this process, written before it exits.
  auto final_checkpoint = [&](const char* reason) -> bool {
    if (options.autosaver == nullptr) return true;
    checkpoint(reason);
    return options.autosaver->wait_idle();
  };

  enum class End { kDone, kSignal, kWalltime } end = End::kDone;
  try {
    for (;;) {
      const WorldState& s = world.state();
      const double dt = world.params().dt;
      if (s.time + 0.5 * dt >= options.until) break;
      const std::size_t applied_before = options.schedule.applied;
      apply_due_changes(world, options.schedule);
      if (options.recorder != nullptr) {
        for (std::size_t k = applied_before; k < options.schedule.applied; ++k) {
          options.recorder->record_command(s.step, s.time,
                                           journal_line(options.schedule.changes[k].text));
        }
      }
      if (stop_signal() != 0) {
        end = End::kSignal;
        break;
      }
      if (options.stop_after_s > 0 && (s.step & 63) == 0 &&
          std::chrono::duration<double>(clock::now() - options.started).count() >=
              options.stop_after_s) {
        end = End::kWalltime;
        break;
      }
      if (take_checkpoint_request()) checkpoint("SIGUSR1");
      if (s.time + 0.5 * dt >= next_autosave) {
        checkpoint("autosave");
        next_autosave = next_autosave_after(s.time, dt, options.autosave_every);
      }

      world.step();
      if (options.recorder != nullptr) options.recorder->after_step(world);

      if ((world.state().step & 63) != 0) continue;
      const auto now = clock::now();
      const double since = std::chrono::duration<double>(now - last_report).count();
      if (since < options.progress_every_s) continue;
      const Observables& o = world.observables();
      const double elapsed = std::chrono::duration<double>(now - start).count();
      const double done = world.state().time - t_start;
      const double eta = done > 0 ? elapsed * (options.until - world.state().time) / done : -1.0;
      const double rate =
          static_cast<double>(world.timings().rod_steps - rod_steps_at_report) / since;
      spdlog::info("t={:.3f}/{:g} N={} Q={:.3f} <Px>={:.4g} <Pz>={:.4g} rod-steps/s={:.3g} ETA {}",
                   world.state().time, options.until, world.state().rods.size(), o.Q,
                   o.pressure_x, o.pressure_z, rate, format_duration(eta));
      last_report = now;
      rod_steps_at_report = world.timings().rod_steps;
    }
  } catch (const SimulationError& err) {
    if (options.autosaver != nullptr) options.autosaver->wait_idle();
    spdlog::error("simulation stopped: {}; the last checkpoint stays valid", err.what());
    result_out << "state_hash=" << hash_hex(world.state_hash()) << std::endl;
    close_record(options.recorder);  // the rows up to the failed step
    return kExitSoftware;
  } catch (const ParamError& err) {
    if (options.autosaver != nullptr) options.autosaver->wait_idle();
    spdlog::error("scheduled change rejected at step {}: {}", world.state().step, err.what());
    close_record(options.recorder);
    return kExitConfig;
  }

  const WorldState& s = world.state();
  const double elapsed = std::chrono::duration<double>(clock::now() - start).count();
  switch (end) {
    case End::kSignal: {
      const int signo = stop_signal();
      spdlog::info("{} at step {} t={:.6g}: writing a checkpoint, then exiting",
                   stop_signal_name(signo), s.step, s.time);
      if (!final_checkpoint(stop_signal_name(signo))) return kExitCantCreate;
      close_record(options.recorder);
      spdlog::info("stopped at step {} t={:.6g} with {} rods after {}; state hash {}; resume with "
                   "--restart auto", s.step, s.time, s.rods.size(), format_duration(elapsed),
                   hash_hex(world.state_hash()));
      return kExitOk;
    }
    case End::kWalltime: {
      spdlog::warn("wall-time limit: stopping at step {} t={:.6g} after {}", s.step, s.time,
                   format_duration(std::chrono::duration<double>(clock::now() - options.started).count()));
      if (!final_checkpoint("max-walltime")) return kExitCantCreate;
      close_record(options.recorder);
      spdlog::info("exiting {} so the job can be resubmitted with --restart auto", kExitTempFail);
      return kExitTempFail;
    }
    case End::kDone:
      break;
  }
  spdlog::info("reached t={:.6g} at step {} with {} rods in {}", s.time, s.step, s.rods.size(),
               format_duration(elapsed));
  bool saved = true;
  if (s.step != options.start_step) {
    saved = final_checkpoint("final");
  } else if (options.autosaver != nullptr) {
    saved = options.autosaver->wait_idle();
  }
  close_record(options.recorder);
  result_out << "state_hash=" << hash_hex(world.state_hash()) << std::endl;
  return saved ? kExitOk : kExitCantCreate;
}

}  // namespace

int run_batch(World& world, BatchOptions options, std::ostream& result_out) {
  Recorder* recorder = options.recorder;
  Autosaver* autosaver = options.autosaver;
  try {
    return run_batch_steps(world, std::move(options), result_out);
  } catch (const RecorderError& err) {
    if (autosaver != nullptr) autosaver->wait_idle();
    spdlog::error("{} (at step {}); stopping without a new checkpoint, so that --restart auto "
                  "resumes from the last one with a seamless record", err.what(), world.state().step);
    try {
      recorder->close();
    } catch (const RecorderError&) {  // already reported
    }
    return kExitCantCreate;
  }
}

}  // namespace rods::server
