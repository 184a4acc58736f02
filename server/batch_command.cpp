#include "batch_command.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "checkpoint_writer.hpp"
#include "data_dir.hpp"
#include "exit_codes.hpp"
#include "journal.hpp"
#include "param_json.hpp"
#include "record_segment.hpp"
#include "rods/checkpoint.hpp"
#include "rods/recorder.hpp"
#include "rods/world.hpp"
#include "run_start.hpp"
#include "set_option.hpp"
#include "signals.hpp"
#include "sim_runner.hpp"

namespace rods::server {
namespace fs = std::filesystem;
namespace {

// The run's --set options become its timed changes: those given, for a fresh run; for a
// restart, those stored in the checkpoint (other ones given are refused), or the ones given
// when it stored none (a daemon's checkpoint), as long as they lie after it.
void take_set_options(const RunCommand& c, std::vector<PendingChange> given, RunStart& start) {
  const WorldState& s = start.world->state();
  const double dt = start.world->params().dt;
  if (!start.source.empty() && start.state.set_options) {
    if (!c.set.empty() && !same_set_options(c.set, *start.state.set_options)) {
      throw StartupError{kExitConfig, "--set differs from the schedule stored in " + start.source +
                                          "; give the run's own --set options, or none"};
    }
    return;
  }
  for (const PendingChange& change : given) {
    if (!start.source.empty() && *change.at_time + 0.5 * dt <= s.time) {
      throw StartupError{kExitConfig, "--set '" + change.text + "' lies before the checkpoint's t = " +
                                          std::to_string(s.time)};
    }
  }
  try {
    check_set_options(given, start.world->params());
  } catch (const ParamError& err) {
    throw StartupError{kExitConfig, err.what()};
  }
  for (PendingChange& change : given) {
    change.at_step = PendingChanges::boundary_for_time(s.step, s.time, dt, *change.at_time);
    start.state.pending.add(std::move(change));
  }
  start.state.set_options = c.set;
}

// The recorder's hooks in batch mode: a failure stops the run (RunnerOptions::batch).
void attach_record(SimRunner& runner, Recorder& record) {
  runner.after_step([&record](const World& w) { record.after_step(w); });
  runner.add_extensions([&record](std::map<std::string, std::string>& extensions) {
    record.flush(/*durable=*/true);  // every row the checkpoint covers is on disk first
    extensions[kRecorderExtension] = record.cursor();
  });
  runner.on_journal([&record](std::int64_t step, double time, const std::string& line) {
    record.record_command(step, time, line);
  });
}

// Closes the record at the end of the run and says what it cost; false when that failed.
bool close_record(Recorder& record, SimRunner::End end) {
  try {
    record.close();
  } catch (const RecorderError& err) {
    if (end != SimRunner::End::kHookFailed) spdlog::error("{}", err.what());  // else already reported
    return false;
  }
  const Recorder::Stats& r = record.stats();
  spdlog::info("recorded {} samples, {} snapshots, {} fields, {} lineage rows, {} commands in {} "
               "({} blocks, {:.2f} s in the recorder)", r.samples, r.snapshots, r.fields,
               r.lineage_rows, r.commands, record.path(), r.blocks, r.seconds);
  return true;
}

int run_batch(const RunCommand& c, std::ostream& out) {
  const auto started = std::chrono::steady_clock::now();
  // First of all: a SIGTERM or SIGUSR1 that arrives while the run is being set up is kept for
  // the first step boundary instead of killing the process (their default action).
  install_signal_handlers();
  check_restart_option(c);
  check_environment();
  const Params config = load_config(c.config_path);
  std::vector<PendingChange> set_changes;
  try {
    set_changes = parse_set_options(c.set);
  } catch (const ParamError& err) {
    throw StartupError{kExitConfig, err.what()};
  } catch (const std::invalid_argument& err) {
    throw StartupError{kExitUsage, err.what()};
  }
  std::unique_ptr<DataDir> dir;
  if (!c.data_dir.empty()) dir = std::make_unique<DataDir>(c.data_dir, c.keep_checkpoints);
  RunStart start = resolve_run_start(c, dir.get(), config, "--set");
  const WorldState& s = start.world->state();
  // A run never goes backwards: an --until before its time is a mistake in the command line.
  if (!start.source.empty() && c.until + 0.5 * start.world->params().dt < s.time) {
    throw StartupError{kExitUsage, fmt::format("--until {} lies before the run's current time t = {:.6g} "
                                               "({}); give a later --until to continue it, or another "
                                               "--data-dir for a new run", c.until, s.time, start.source)};
  }
  take_set_options(c, std::move(set_changes), start);

  std::unique_ptr<CheckpointWriter> writer;
  std::unique_ptr<Recorder> record;
  if (dir) {
    writer = std::make_unique<CheckpointWriter>(dir->checkpoints());
    try {
      record = open_record_segment(dir->path(), start.source, c.record_flush_every_s, *start.world,
                                   start.recorder_cursor);
    } catch (const RecorderError& err) {
      throw StartupError{kExitCantCreate, err.what()};
    }
  }
  RunnerOptions options;
  options.batch = true;
  options.progress_every_s = c.progress_every_s;
  options.autosave_every = dir ? c.autosave_every : 0.0;
  options.started = started;
  options.stop_after_s = wall_time_limit_s(c);
  options.pause_at = c.until;
  options.resumed_at_step = start.resumed_at_step;
  log_run_start(start, fmt::format("running to t = {}", c.until));
  SimRunner runner(std::move(*start.world), options, writer.get(), nullptr, std::move(start.state));
  if (record) attach_record(runner, *record);
  int code = runner.run_here();
  writer.reset();  // the writes still queued finish first
  if (record && !close_record(*record, runner.end()) && code == kExitOk) return kExitCantCreate;
  if (runner.end() == SimRunner::End::kTarget || runner.end() == SimRunner::End::kSimulationError) {
    out << "state_hash=" << runner.snapshot()->state_hash << std::endl;
  }
  return code;
}

int replay(const RunCommand& c, const std::string& journal_path, std::ostream& out) {
  std::string config_path = c.config_path;
  if (config_path.empty()) {
    const fs::path beside = fs::path(journal_path).parent_path() / "run.toml";
    std::error_code ec;
    if (fs::exists(beside, ec)) config_path = beside.string();
  }
  Params params = load_config(config_path);
  try {
    if (c.threads > 0) set_param(params, "threads", ParamValue{c.threads});
    validate(params);
  } catch (const ParamError& err) {
    throw StartupError{kExitConfig, std::string("replay: ") + err.what()};
  }
  std::vector<Json> entries;
  try {
    entries = read_journal(journal_path);
  } catch (const std::runtime_error& err) {
    throw StartupError{kExitNoInput, err.what()};
  }
  // The journal's `set` entries are the changes, each at the boundary where it took effect.
  DaemonState state;
  std::int64_t last_step = 0;
  std::int64_t last_set_step = 0;
  try {
    for (const Json& e : entries) {
      const std::int64_t step = e.at("step").get<std::int64_t>();
      if (e.at("op") == "set") {
        if (step < last_set_step) {
          throw StartupError{kExitDataError, "journal entry seq " + e.value("seq", Json()).dump() +
                                                 " is out of order (step " + e.at("step").dump() + ")"};
        }
        const auto value = param_value_from_json(e.at("value"));
        if (!value) throw StartupError{kExitDataError, "journal entry with a bad value: " + e.dump()};
        state.pending.add({0, e.at("name").get<std::string>(), *value, step, std::nullopt, "replay", ""});
        last_set_step = step;
      }
      last_step = std::max(last_step, step);
    }
  } catch (const Json::exception& err) {
    throw StartupError{kExitDataError, journal_path + ": " + err.what()};
  }
  spdlog::info("replaying {} ({} entries, {} parameter changes) from {} to {}", journal_path,
               entries.size(), state.pending.size(), config_path.empty() ? "the built-in defaults" : config_path,
               c.until > 0 ? fmt::format("t = {}", c.until) : fmt::format("step {}", last_step));
  RunnerOptions options;
  options.batch = true;
  options.progress_every_s = c.progress_every_s;
  options.autosave_every = 0.0;
  if (c.until > 0) options.pause_at = c.until;
  else options.pause_at_step = last_step;
  SimRunner runner(World(params), options, nullptr, nullptr, std::move(state));
  const int code = runner.run_here();
  if (runner.end() == SimRunner::End::kTarget) {
    const auto snap = runner.snapshot();
    out << "step=" << snap->step << "\n"
        << "state_hash=" << snap->state_hash << std::endl;
  }
  return code;
}

}  // namespace

int run_batch_command(const RunCommand& command, std::ostream& out) {
  return with_exit_codes([&] { return run_batch(command, out); });
}

int run_replay(const RunCommand& command, const std::string& journal, std::ostream& out) {
  return with_exit_codes([&] { return replay(command, journal, out); });
}

int inspect_checkpoint(const std::string& path, std::ostream& out) {
  CheckpointInfo info;
  Checkpoint ckpt;
  try {
    ckpt = read_checkpoint(path, &info);
  } catch (const CheckpointError& err) {
    spdlog::error("{}", err.what());
    return err.kind() == CheckpointErrorKind::kMissing ? kExitNoInput : kExitDataError;
  }
  out << "file=" << path << "\n"
      << "format_version=" << info.format_version << "\n"
      << "build_id=" << info.build_id << "\n"
      << "file_bytes=" << info.file_bytes << "\n"
      << "payload_bytes=" << info.payload_bytes << "\n"
      << "step=" << info.step << "\n"
      << "time=" << fmt::format("{:.17g}", info.time) << "\n"
      << "rods=" << info.rods << "\n"
      << "next_id=" << ckpt.state.next_id << "\n"
      << "divisions=" << ckpt.state.divisions << "\n"
      << "exits=" << ckpt.state.exits_low << "," << ckpt.state.exits_high << "\n";
  for (const auto& [key, value] : ckpt.extensions) out << "extension=" << key << "\n";
  for (const std::string& name : changed_params(Params{}, ckpt.params)) {
    out << "param." << name << "=" << format_param_value(get_param(ckpt.params, name)) << "\n";
  }
  out << "state_hash=" << hash_hex(info.state_hash) << std::endl;
  return kExitOk;
}

double parse_duration(const std::string& text) {
  const auto bad = [&] {
    return std::invalid_argument("duration '" + text +
                                 "': expected seconds or NUMBER[smhd]..., e.g. 3600, 90m, 1h30m");
  };
  if (text.empty()) throw bad();
  double total = 0.0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(text.substr(pos), &used);
    } catch (const std::exception&) {
      throw bad();
    }
    if (!std::isfinite(value) || value < 0) throw bad();
    pos += used;
    double unit = 1.0;
    if (pos < text.size()) {
      switch (text[pos]) {
        case 's': unit = 1; break;
        case 'm': unit = 60; break;
        case 'h': unit = 3600; break;
        case 'd': unit = 86400; break;
        default: throw bad();
      }
      ++pos;
    } else if (total > 0) {
      throw bad();  // "1h30" is ambiguous
    }
    total += value * unit;
  }
  return total;
}

}  // namespace rods::server
