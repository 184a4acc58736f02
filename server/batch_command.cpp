#include "batch_command.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

#include "autosaver.hpp"
#include "batch_runner.hpp"
#include "data_dir.hpp"
#include "exit_codes.hpp"
#include "fresh_world.hpp"
#include "record_segment.hpp"
#include "rods/checkpoint.hpp"
#include "rods/recorder.hpp"
#include "rods/world.hpp"
#include "schedule.hpp"
#include "signals.hpp"

namespace rods::server {
namespace {

// A startup failure with its exit code; the message is logged once, in run_batch_command.
struct Fail {
  int code;
  std::string message;
};

int exit_code_for(const CheckpointError& err) {
  return err.kind() == CheckpointErrorKind::kMissing ? kExitNoInput : kExitDataError;
}

// Names of the parameters that differ, leaving out those that only choose how the run executes.
std::vector<std::string> differing_physics(const Params& a, const Params& b) {
  std::vector<std::string> out = changed_params(a, b);
  std::erase(out, std::string("threads"));
  return out;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// Where the run starts.
struct Start {
  std::optional<Checkpoint> checkpoint;  // none: a fresh run
  std::string source;                    // the checkpoint file
  CheckpointInfo info;
  std::optional<Params> fresh_params;    // the parameters of a fresh run
};

Params load_config(const BatchCommand& c) {
  Params params;
  if (!c.config_path.empty()) {
    std::error_code ec;
    if (!std::filesystem::exists(c.config_path, ec)) {
      throw Fail{kExitNoInput, "config file '" + c.config_path + "' does not exist"};
    }
    try {
      params = params_from_toml_file(c.config_path);
    } catch (const ParamError& err) {
      throw Fail{kExitConfig, std::string("config: ") + err.what()};
    }
  }
  return params;
}

void check_config_matches(const Params& config, const Params& run, const std::string& run_source) {
  const std::vector<std::string> diff = differing_physics(config, run);
  if (!diff.empty()) {
    throw Fail{kExitConfig, "--config differs from the run in " + run_source + " in: " + join(diff) +
                                "; a run continues with its own parameters (change live ones with "
                                "--set), or start a new run in another --data-dir"};
  }
}

Start resolve_start(const BatchCommand& c, DataDir* dir) {
  Start start;
  if (c.restart == "never") {
    if (dir != nullptr && dir->holds_run()) {
      const auto files = dir->checkpoints().list();
      throw Fail{kExitCantCreate,
                 "data directory '" + dir->path() + "' already holds a run (" +
                     (files.empty() ? std::string("run.toml")
                                    : std::to_string(files.size()) + " checkpoint(s), newest " +
                                          std::filesystem::path(files.front()).filename().string()) +
                     "); continue it with --restart auto, or choose another --data-dir"};
    }
    return start;
  }
  if (c.restart == "auto") {
    std::optional<CheckpointStore::Loaded> loaded;
    try {
      loaded = dir->checkpoints().load_newest();
    } catch (const CheckpointError& err) {
      throw Fail{exit_code_for(err), std::string("cannot restart: ") + err.what()};
    }
    if (!loaded) return start;  // nothing saved yet: the run starts (again) from t = 0
    std::vector<std::string> damaged;
    for (const CheckpointError& err : loaded->rejected) {
      spdlog::warn("{} ; falling back to an older checkpoint", err.what());
      damaged.push_back(err.source());
    }
    if (!loaded->rejected.empty()) spdlog::warn("falling back to {}", loaded->path);
    try {
      for (const std::string& moved : dir->checkpoints().set_aside_after(loaded->info.step, damaged)) {
        spdlog::warn("moved newer checkpoint aside: {}", moved);
      }
    } catch (const CheckpointWriteError& err) {
      throw Fail{kExitCantCreate, err.what()};
    }
    start.checkpoint = std::move(loaded->checkpoint);
    start.source = loaded->path;
    start.info = loaded->info;
    return start;
  }
  try {
    start.checkpoint = read_checkpoint(c.restart, &start.info);
  } catch (const CheckpointError& err) {
    throw Fail{exit_code_for(err), std::string("cannot restart: ") + err.what()};
  }
  start.source = c.restart;
  if (dir != nullptr) {
    try {
      for (const std::string& moved : dir->checkpoints().set_aside_after(start.info.step)) {
        spdlog::warn("moved newer checkpoint aside: {}", moved);
      }
    } catch (const CheckpointWriteError& err) {
      throw Fail{kExitCantCreate, err.what()};
    }
  }
  return start;
}

// A new segment of the run's HDF5 record, taking up the cadences where the checkpoint left them.
std::unique_ptr<Recorder> open_record(const BatchCommand& c, const DataDir& dir, const Start& start,
                                      const World& world) {
  std::string cursor;
  if (start.checkpoint) {
    if (auto it = start.checkpoint->extensions.find(kRecorderExtension);
        it != start.checkpoint->extensions.end()) {
      cursor = it->second;
    }
  }
  try {
    return open_record_segment(dir.path(), start.source, c.record_flush_every_s, world, cursor);
  } catch (const RecorderError& err) {
    throw Fail{kExitCantCreate, err.what()};
  }
}

int run(const BatchCommand& c, std::ostream& out) {
  const auto started = std::chrono::steady_clock::now();
  // First of all: a SIGTERM or SIGUSR1 that arrives while the run is being set up is kept for
  // the first step boundary instead of killing the process (their default action).
  install_signal_handlers();
  if (c.restart.empty()) {
    throw Fail{kExitUsage, "--restart needs auto, never or a checkpoint path"};
  }
  if (c.restart == "auto" && c.data_dir.empty()) {
    throw Fail{kExitUsage, "--restart auto needs --data-dir (the directory to resume from)"};
  }
  const Params config = load_config(c);
  Schedule schedule;
  try {
    schedule = make_schedule(c.set);
  } catch (const ParamError& err) {
    throw Fail{kExitConfig, err.what()};
  } catch (const std::invalid_argument& err) {
    throw Fail{kExitUsage, err.what()};
  }

  std::unique_ptr<DataDir> dir;
  if (!c.data_dir.empty()) {
    try {
      dir = std::make_unique<DataDir>(c.data_dir, c.keep_checkpoints);
    } catch (const DataDirError& err) {
      throw Fail{err.exit_code(), err.what()};
    }
  }
  Start start = resolve_start(c, dir.get());

  std::optional<Params> run_toml;
  if (dir) {
    try {
      run_toml = dir->run_params();
    } catch (const ParamError& err) {
      throw Fail{kExitConfig, dir->run_params_path() + ": " + err.what()};
    }
  }

  std::optional<World> world;
  std::int64_t start_step = -1;
  if (!start.checkpoint) {
    // A fresh run; in a directory whose run never got to its first checkpoint, that run again.
    Params params = config;
    if (run_toml) {
      if (!c.config_path.empty()) check_config_matches(config, *run_toml, dir->run_params_path());
      params = *run_toml;
      spdlog::info("no checkpoint in {} yet: starting its run from t = 0 again", dir->path());
    }
    try {
      if (c.threads > 0) set_param(params, "threads", ParamValue{c.threads});
      else if (run_toml && !c.config_path.empty()) params.threads = config.threads;
      validate(params);
      world.emplace(fresh_world(params));
    } catch (const ParamError& err) {
      throw Fail{kExitConfig, std::string("config: ") + err.what()};
    }
    if (dir && !run_toml) dir->write_run_params(params, "resolved parameters of the run started in this directory");
    spdlog::info("{} rods, seed {}, dt {}, {} thread(s); running to t = {}",
                 world->state().rods.size(), params.seed, params.dt, params.threads, c.until);
  } else {
    Checkpoint& ckpt = *start.checkpoint;
    // A run never goes backwards: an --until before its time is a mistake in the command line.
    if (c.until + 0.5 * ckpt.params.dt < ckpt.state.time) {
      throw Fail{kExitUsage, fmt::format("--until {} lies before the run's current time t = {:.6g} ({}); "
                                         "give a later --until to continue it, or another --data-dir "
                                         "for a new run", c.until, ckpt.state.time, start.source)};
    }
    if (start.info.build_id != RODS_BUILD_ID) {
      spdlog::warn("{} was written by build {}; this is {}: the continuation is bit-exact only with "
                   "the same build", start.source, start.info.build_id, RODS_BUILD_ID);
    }
    if (!c.config_path.empty()) {
      if (run_toml) check_config_matches(config, *run_toml, dir->run_params_path());
      else spdlog::info("--config: the run continues with the parameters stored in {}", start.source);
    }
    Params params = ckpt.params;
    try {
      if (c.threads > 0) set_param(params, "threads", ParamValue{c.threads});
      else if (!c.config_path.empty()) params.threads = config.threads;
      validate(params);
    } catch (const ParamError& err) {
      throw Fail{kExitConfig, std::string("config: ") + err.what()};
    }
    // The schedule the run was started with travels in the checkpoint.
    if (auto it = ckpt.extensions.find(kScheduleExtension); it != ckpt.extensions.end()) {
      Schedule stored;
      try {
        stored = decode_schedule(it->second);
      } catch (const std::invalid_argument& err) {
        throw Fail{kExitDataError, "checkpoint '" + start.source + "': " + err.what()};
      }
      if (!schedule.changes.empty() && !schedule.same_changes(stored)) {
        throw Fail{kExitConfig, "--set differs from the schedule stored in " + start.source +
                                    "; give the run's own --set options, or none"};
      }
      schedule = std::move(stored);
    } else {
      for (const ScheduledChange& change : schedule.changes) {
        if (change.time + 0.5 * params.dt <= ckpt.state.time) {
          throw Fail{kExitConfig, "--set '" + change.text + "' lies before the checkpoint's t = " +
                                      std::to_string(ckpt.state.time)};
        }
      }
    }
    for (const auto& [key, value] : ckpt.extensions) {
      if (key != kScheduleExtension && key != kRecorderExtension) {
        spdlog::info("checkpoint extension '{}' is not used in batch mode", key);
      }
    }
    if (dir && !run_toml) {
      dir->write_run_params(params, "parameters at the restart from " + start.source + " (step " +
                                        std::to_string(ckpt.state.step) + ")");
    }
    start_step = ckpt.state.step;
    try {
      world.emplace(params, std::move(ckpt.state));
    } catch (const std::exception& err) {
      throw Fail{kExitDataError, "checkpoint '" + start.source + "': " + err.what()};
    }
    spdlog::info("restarted from {} at step {} t={:.6g}: {} rods, state hash {}; {} thread(s); "
                 "running to t = {}", start.source, world->state().step, world->state().time,
                 world->state().rods.size(), hash_hex(world->state_hash()), params.threads, c.until);
  }
  try {
    check_schedule(schedule, world->params());
  } catch (const ParamError& err) {
    throw Fail{kExitConfig, err.what()};
  }

  BatchOptions options;
  options.until = c.until;
  options.progress_every_s = c.progress_every_s;
  options.autosave_every = dir ? c.autosave_every : 0.0;
  options.started = started;
  if (c.max_walltime_s > 0) {
    const double margin = c.walltime_margin_s >= 0 ? c.walltime_margin_s
                                                   : std::min(60.0, c.max_walltime_s / 20.0);
    options.stop_after_s = std::max(c.max_walltime_s - margin, 1e-3);
  }
  options.schedule = std::move(schedule);
  options.start_step = start_step;
  std::unique_ptr<Autosaver> autosaver;
  std::unique_ptr<Recorder> recorder;
  if (dir) {
    autosaver = std::make_unique<Autosaver>(dir->checkpoints());
    options.autosaver = autosaver.get();
    recorder = open_record(c, *dir, start, *world);
    options.recorder = recorder.get();
  }
  return run_batch(*world, std::move(options), out);
}

}  // namespace

int run_batch_command(const BatchCommand& command, std::ostream& out) {
  try {
    return run(command, out);
  } catch (const Fail& fail) {
    spdlog::error("{}", fail.message);
    return fail.code;
  } catch (const DataDirError& err) {
    spdlog::error("{}", err.what());
    return err.exit_code();
  } catch (const std::exception& err) {
    spdlog::error("{}", err.what());
    return kExitSoftware;
  }
}

int inspect_checkpoint(const std::string& path, std::ostream& out) {
  CheckpointInfo info;
  Checkpoint ckpt;
  try {
    ckpt = read_checkpoint(path, &info);
  } catch (const CheckpointError& err) {
    spdlog::error("{}", err.what());
    return exit_code_for(err);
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
