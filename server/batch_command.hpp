// `rodd --batch`: resolve where the run starts (fresh, or a checkpoint: --restart), set up the
// data directory, autosaves and signals, and run to --until (batch_runner.hpp).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace rods::server {

struct BatchCommand {
  double until = 0.0;
  std::string config_path;            // "" : defaults
  std::int64_t threads = 0;           // 0 : from the config (fresh) or the checkpoint (restart)
  double progress_every_s = 5.0;
  std::string data_dir;               // "" : no checkpoints are written
  double autosave_every = 100.0;      // simulation time; 0 : only final and signal checkpoints
  int keep_checkpoints = 3;
  std::string restart = "never";      // never | auto | PATH
  double max_walltime_s = 0.0;        // 0 : no limit
  double walltime_margin_s = -1.0;    // < 0 : min(60 s, max_walltime / 20)
  std::vector<std::string> set;       // "T:name=value"
  double record_flush_every_s = 10.0; // wall seconds between blocks of the HDF5 record at most
};

// Returns the process exit code (exit_codes.hpp); prints `state_hash=<hex>` on `out` when the
// run reaches --until.
int run_batch_command(const BatchCommand& command, std::ostream& out);

// `rodd --inspect-checkpoint PATH`: checks a checkpoint and prints what it holds as key=value
// lines. Returns 0, 65 (damaged, foreign, newer format) or 66 (missing).
int inspect_checkpoint(const std::string& path, std::ostream& out);

// "90", "90s", "15m", "2h", "1d", "1h30m", "2.5h" → seconds. Throws std::invalid_argument.
double parse_duration(const std::string& text);

}  // namespace rods::server
