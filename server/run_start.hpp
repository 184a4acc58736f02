// The one start-up path of rodd, for `rodd --batch` and the daemon alike: the config, the data
// directory and its run.toml, --restart never|auto|PATH, --threads, and what a checkpoint
// carries beside the World (the daemon's state with its pending changes, the --set options of
// a batch run, the HDF5 record's cursor, the journal). Every failure is a StartupError with its
// exit code (exit_codes.hpp, server/CHECKPOINTS.md "Exit codes"), logged once by with_exit_codes.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "batch_command.hpp"
#include "data_dir.hpp"
#include "exit_codes.hpp"
#include "rods/params.hpp"
#include "rods/world.hpp"
#include "sim_runner.hpp"

namespace rods::server {

// A start-up failure: its exit code (exit_codes.hpp) and the message for the log.
class StartupError : public ExitError {
 public:
  using ExitError::ExitError;
};

// --config, or the defaults when there is none. Throws StartupError (66 missing, 78 invalid).
Params load_config(const std::string& path);

// How long the run may go on before it stops with a checkpoint (exit 75): --max-walltime less
// the margin (default min(60 s, max-walltime / 20)); 0: no limit. [s]
double wall_time_limit_s(const RunCommand& c);

// Where the run starts.
struct RunStart {
  std::optional<World> world;
  DaemonState state;               // what the checkpoint carried beside the World; empty if fresh
  bool has_daemon_state = false;   // it had the extension "daemon.state"
  std::string source;              // the checkpoint resumed from; "" for a fresh run
  std::int64_t resumed_at_step = -1;
  std::string recorder_cursor;     // the HDF5 record's cursor in the checkpoint
  std::optional<std::string> journal;  // the journal up to the checkpoint, as it carried it
};

// Refuses an empty --restart, and --restart auto without --data-dir (usage errors, before the
// data directory is touched). Throws StartupError.
void check_restart_option(const RunCommand& c);

// Resolves the process-wide execution settings of the environment, RODS_SIMD (rods/simd.hpp)
// and RODS_TEAM (rods/team_use.hpp), so that a bad value is a usage error (64) before anything
// is touched, not an internal error when the first World is made. Throws StartupError.
void check_environment();

// Resolves --restart in `dir` (null: a batch run without --data-dir), checks the config against
// the run's run.toml, applies --threads, and writes run.toml when the directory has none.
// `steering` says how this mode changes live parameters (for the message that refuses a
// config contradicting the run). Throws StartupError.
RunStart resolve_run_start(const RunCommand& c, DataDir* dir, const Params& config,
                           const std::string& steering);

// One log line for the start: the new run or the checkpoint resumed from, then `then`.
void log_run_start(const RunStart& start, const std::string& then);

// Runs `body` and returns its exit code; a start-up failure is logged once and becomes its code
// (an ExitError, such as StartupError or DataDirError, its own; anything else 70).
int with_exit_codes(const std::function<int()>& body);

}  // namespace rods::server
