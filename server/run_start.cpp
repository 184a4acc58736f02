#include "run_start.hpp"
#include "rods/build_id.hpp"
#include "rods/simd.hpp"
#include "rods/team_use.hpp"
#include "rods/time_step_advice.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

#include "exit_codes.hpp"
#include "fresh_world.hpp"
#include "rods/checkpoint.hpp"
#include "rods/recorder.hpp"
#include "sample_json.hpp"
#include "set_option.hpp"

namespace rods::server {
namespace fs = std::filesystem;
namespace {

int exit_code_for(const CheckpointError& err) {
  return err.kind() == CheckpointErrorKind::kMissing ? kExitNoInput : kExitDataError;
}

void check_config_matches(const Params& config, const Params& run, const std::string& source,
                          const std::string& steering) {
  std::vector<std::string> diff = changed_params(config, run);
  std::erase(diff, std::string("threads"));  // chooses how the run executes, not what it computes
  if (diff.empty()) return;
  std::string names;
  for (const std::string& d : diff) names += (names.empty() ? "" : ", ") + d;
  throw StartupError{kExitConfig, "--config differs from the run in " + source + " in: " + names +
                                      "; a run continues with its own parameters (change live ones with " +
                                      steering + "), or start a new run in another --data-dir"};
}

// --threads, else the config's when one is given; then the whole set is validated.
void apply_threads(Params& params, const RunCommand& c, const Params& config) {
  try {
    if (c.threads > 0) set_param(params, "threads", ParamValue{c.threads});
    else if (!c.config_path.empty()) params.threads = config.threads;
    validate(params);
  } catch (const ParamError& err) {
    throw StartupError{kExitConfig, std::string("config: ") + err.what()};
  }
}

void set_aside_newer(DataDir& dir, std::int64_t step, const std::vector<std::string>& damaged = {}) {
  try {
    for (const std::string& moved : dir.checkpoints().set_aside_after(step, damaged)) {
      spdlog::warn("moved newer checkpoint aside: {}", moved);
    }
  } catch (const CheckpointWriteError& err) {
    throw StartupError{kExitCantCreate, err.what()};
  }
}

// The checkpoint --restart names, if any.
std::optional<Checkpoint> find_checkpoint(const RunCommand& c, DataDir* dir, CheckpointInfo& info,
                                          std::string& source) {
  if (c.restart == "never") {
    if (dir != nullptr && dir->holds_run()) {
      const auto files = dir->checkpoints().list();
      throw StartupError{kExitCantCreate,
                         "data directory '" + dir->path() + "' already holds a run (" +
                             (files.empty() ? std::string("run.toml")
                                            : std::to_string(files.size()) + " checkpoint(s), newest " +
                                                  fs::path(files.front()).filename().string()) +
                             "); continue it with --restart auto, or choose another --data-dir"};
    }
    return std::nullopt;
  }
  if (c.restart == "auto") {
    std::optional<CheckpointStore::Loaded> loaded;
    try {
      loaded = dir->checkpoints().load_newest();
    } catch (const CheckpointError& err) {
      throw StartupError{exit_code_for(err), std::string("cannot restart: ") + err.what()};
    }
    if (!loaded) return std::nullopt;  // nothing saved yet: the run starts (again) from t = 0
    std::vector<std::string> damaged;
    for (const CheckpointError& err : loaded->rejected) {
      spdlog::warn("{}; falling back to an older checkpoint", err.what());
      damaged.push_back(err.source());
    }
    if (!loaded->rejected.empty()) spdlog::warn("falling back to {}", loaded->path);
    set_aside_newer(*dir, loaded->info.step, damaged);
    info = loaded->info;
    source = loaded->path;
    return std::move(loaded->checkpoint);
  }
  std::optional<Checkpoint> ckpt;
  try {
    ckpt = read_checkpoint(c.restart, &info);
  } catch (const CheckpointError& err) {
    throw StartupError{exit_code_for(err), std::string("cannot restart: ") + err.what()};
  }
  source = c.restart;
  if (dir != nullptr) set_aside_newer(*dir, info.step);
  return ckpt;
}

// What the checkpoint carries beside the World, for the run loop to continue with.
void restore_run_state(const Checkpoint& ckpt, const Params& params, RunStart& start) {
  const auto& ext = ckpt.extensions;
  auto damaged = [&](const std::exception& err) {
    return StartupError{kExitDataError, "checkpoint '" + start.source + "': " + err.what()};
  };
  if (auto it = ext.find(kRecorderExtension); it != ext.end()) start.recorder_cursor = it->second;
  if (auto it = ext.find(kDaemonJournalExtension); it != ext.end()) start.journal = it->second;
  if (auto it = ext.find(kDaemonStateExtension); it != ext.end()) {
    try {
      start.state = DaemonState::decode(it->second);
    } catch (const std::invalid_argument& err) {
      throw damaged(err);
    }
    start.has_daemon_state = true;
  } else if (auto b = ext.find(kLegacyScheduleExtension); b != ext.end()) {
    // A batch checkpoint of an older build: its --set changes still pending carry on.
    try {
      LegacySchedule legacy = decode_legacy_schedule(b->second);
      for (PendingChange& c : legacy.not_applied) {
        c.at_step = PendingChanges::boundary_for_time(ckpt.state.step, ckpt.state.time, params.dt, *c.at_time);
        start.state.pending.add(std::move(c));
      }
      start.state.set_options = std::move(legacy.options);
    } catch (const std::invalid_argument& err) {
      throw damaged(err);
    }
  }
  if (auto it = ext.find(kDaemonSampleExtension); it != ext.end()) {
    try {
      start.state.sample = std::make_shared<const Observables>(sample_from_json(Json::parse(it->second)));
    } catch (const std::exception& err) {  // only status is poorer for it until the next sample
      spdlog::warn("{}: {}; status shows no sample until the first one", start.source, err.what());
    }
  }
}

}  // namespace

Params load_config(const std::string& path) {
  if (path.empty()) return Params{};
  std::error_code ec;
  if (!fs::exists(path, ec)) throw StartupError{kExitNoInput, "config file '" + path + "' does not exist"};
  try {
    return params_from_toml_file(path);
  } catch (const ParamError& err) {
    throw StartupError{kExitConfig, std::string("config: ") + err.what()};
  }
}

double wall_time_limit_s(const RunCommand& c) {
  if (!(c.max_walltime_s > 0)) return 0.0;
  const double margin = c.walltime_margin_s >= 0 ? c.walltime_margin_s : std::min(60.0, c.max_walltime_s / 20.0);
  return std::max(c.max_walltime_s - margin, 1e-3);
}

void check_restart_option(const RunCommand& c) {
  if (c.restart.empty()) throw StartupError{kExitUsage, "--restart needs auto, never or a checkpoint path"};
  if (c.restart == "auto" && c.data_dir.empty()) {
    throw StartupError{kExitUsage, "--restart auto needs --data-dir (the directory to resume from)"};
  }
}

void check_environment() {
  try {
    (void)simd_level();
    (void)team_use();
  } catch (const std::invalid_argument& err) {
    throw StartupError{kExitUsage, std::string(err.what()) + " (unset it for the default, auto)"};
  }
}

RunStart resolve_run_start(const RunCommand& c, DataDir* dir, const Params& config,
                           const std::string& steering) {
  check_restart_option(c);
  RunStart start;
  CheckpointInfo info;
  std::optional<Checkpoint> ckpt = find_checkpoint(c, dir, info, start.source);

  std::optional<Params> run_toml;
  if (dir != nullptr) {
    try {
      run_toml = dir->run_params();
    } catch (const ParamError& err) {
      throw StartupError{kExitConfig, dir->run_params_path() + ": " + err.what()};
    }
  }

  if (!ckpt) {
    // A fresh run; in a directory whose run never got to its first checkpoint, that run again.
    Params params = config;
    if (run_toml) {
      if (!c.config_path.empty()) check_config_matches(config, *run_toml, dir->run_params_path(), steering);
      params = *run_toml;
      spdlog::info("no checkpoint in {} yet: starting its run from t = 0 again", dir->path());
    }
    apply_threads(params, c, config);
    try {
      start.world.emplace(fresh_world(params));
    } catch (const ParamError& err) {
      throw StartupError{kExitConfig, std::string("config: ") + err.what()};
    }
    if (dir != nullptr && !run_toml) {
      dir->write_run_params(params, "resolved parameters of the run started in this directory");
    }
    return start;
  }

  if (info.build_id != rods::build_id()) {
    spdlog::warn("{} was written by build {}; this is {}: the continuation is bit-exact only with "
                 "the same build", start.source, info.build_id, rods::build_id());
  }
  if (!c.config_path.empty()) {
    if (run_toml) check_config_matches(config, *run_toml, dir->run_params_path(), steering);
    else spdlog::info("--config: the run continues with the parameters stored in {}", start.source);
  }
  Params params = ckpt->params;
  apply_threads(params, c, config);
  restore_run_state(*ckpt, params, start);
  if (dir != nullptr && !run_toml) {
    dir->write_run_params(params, "parameters at the restart from " + start.source + " (step " +
                                      std::to_string(ckpt->state.step) + ")");
  }
  start.resumed_at_step = ckpt->state.step;
  try {
    start.world.emplace(params, std::move(ckpt->state));
  } catch (const std::exception& err) {
    throw StartupError{kExitDataError, "checkpoint '" + start.source + "': " + err.what()};
  }
  return start;
}

void log_run_start(const RunStart& start, const std::string& then) {
  const World& w = *start.world;
  if (start.source.empty()) {
    spdlog::info("new run: {} rods, seed {}, dt {}, {} thread(s); {}", w.state().rods.size(),
                 w.params().seed, w.params().dt, w.params().threads, then);
  } else {
    spdlog::info("restarted from {} at step {} t={:.6g}: {} rods, state hash {}, {} thread(s), {} pending "
                 "change(s); {}", start.source, w.state().step, w.state().time, w.state().rods.size(),
                 hash_hex(w.state_hash()), w.params().threads, start.state.pending.size(), then);
  }
  if (const std::string advice = time_step_advice(w.params()); !advice.empty()) spdlog::warn("{}", advice);
}

int with_exit_codes(const std::function<int()>& body) {
  try {
    return body();
  } catch (const ExitError& err) {
    spdlog::error("{}", err.what());
    return err.exit_code();
  } catch (const std::exception& err) {
    spdlog::error("{}", err.what());
    return kExitSoftware;
  }
}

}  // namespace rods::server
