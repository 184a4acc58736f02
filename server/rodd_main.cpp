// rodd: the rods daemon. In batch mode (--batch --until T) it runs one colony to time T and
// prints `state_hash=<hex>` as its last line; with --data-dir it checkpoints and restarts
// (server/CHECKPOINTS.md).
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <iostream>

#include "rods/build_id.hpp"
#include "batch_command.hpp"
#include "cli_numbers.hpp"
#include "daemon_command.hpp"
#include "exit_codes.hpp"
#include "rods/params.hpp"
#include "rods/proto/limits.hpp"
#include "run_start.hpp"

int main(int argc, char** argv) {
  using namespace rods::server;
  CLI::App app{"rodd: simulation daemon for proliferating rod-shaped cells in an open channel"};
  RunCommand batch_command;
  bool batch = false;
  std::string log_level = "info";
  bool print_config = false;
  std::string inspect_path;
  std::string max_walltime, walltime_margin;
  // A decimal option >= 0 whose help shows its default.
  const auto add_non_negative = [&app](const std::string& name, double& value, const std::string& help) {
    rods::cli::add_checked_option(app, name, value, help, rods::cli::non_negative_decimal());
  };
  app.set_version_flag("--version", std::string("rodd ") + std::string(rods::build_id()) + " (protocol " +
                                        std::to_string(rods::proto::kProtocolVersion) + ")");
  app.add_flag("--batch", batch, "run to --until without serving the protocol, then exit");
  auto* until = app.add_option("--until", batch_command.until, "simulation time to reach in batch mode")
                    ->check(rods::cli::non_negative_decimal());
  app.add_option("--config", batch_command.config_path, "TOML file of parameters (defaults built in)");
  app.add_option("--threads", batch_command.threads,
                 "threads of the force loop (overrides the config and the checkpoint; results "
                 "do not depend on it)")
      ->check(CLI::Range(1, 256));
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.add_option("--progress-every", batch_command.progress_every_s,
                 "wall seconds between progress lines")
      ->check(rods::cli::positive_decimal());
  app.add_flag("--print-config", print_config, "print the resolved parameters as TOML and exit");
  app.add_option("--data-dir", batch_command.data_dir,
                 "directory of the run: run.toml, checkpoints/, the HDF5 record run-<k>.h5 "
                 "(created if needed)");
  add_non_negative("--autosave-every", batch_command.autosave_every,
                   "simulation time between checkpoints in --data-dir (0: only at the end and on signals)");
  rods::cli::add_checked_option(app, "--keep-checkpoints", batch_command.keep_checkpoints,
                                "how many of the newest checkpoints to keep",
                                CLI::Range(1, 1000000));
  app.add_option("--restart", batch_command.restart,
                 "never: refuse a --data-dir that holds a run; auto: resume from its newest valid "
                 "checkpoint (or start it if it has none); PATH: resume from that checkpoint")
      ->capture_default_str();
  app.add_option("--max-walltime", max_walltime,
                 "checkpoint and exit 75 before this much wall time has passed (3600, 90m, 1h30m)");
  app.add_option("--walltime-margin", walltime_margin,
                 "how long before --max-walltime to stop (default min(60s, max-walltime/20))");
  app.add_option("--set", batch_command.set,
                 "TIME:NAME=VALUE: change a live parameter at the step boundary nearest TIME "
                 "(repeatable; stored in checkpoints)");
  add_non_negative("--record-flush-every", batch_command.record_flush_every_s,
                   "wall seconds between writes of the HDF5 record at most (live readers lag by about "
                   "this; every checkpoint also writes it)");
  app.add_option("--inspect-checkpoint", inspect_path,
                 "check a checkpoint file, print what it holds and exit (0, 65 damaged, 66 missing)");
  DaemonOptions daemon_options;
  add_daemon_options(app, daemon_options);
  try {
    app.parse(argc, argv);
    if (!max_walltime.empty()) batch_command.max_walltime_s = parse_duration(max_walltime);
    if (!walltime_margin.empty()) batch_command.walltime_margin_s = parse_duration(walltime_margin);
    if (batch && daemon_options.replay.empty() && until->count() == 0 && inspect_path.empty() && !print_config) {
      throw std::invalid_argument("--batch needs --until T, the simulation time to run to (e.g. --until 100)");
    }
    if (batch && daemon_options.http.port >= 0) {
      throw std::invalid_argument("--http-port serves the browser view of a daemon, and --batch runs without "
                                  "listening: leave out --http-port, or leave out --batch to watch the run");
    }
  } catch (const CLI::ParseError& err) {
    const int code = app.exit(err);
    return code == 0 ? kExitOk : kExitUsage;
  } catch (const std::invalid_argument& err) {
    std::cerr << "rodd: " << err.what() << "\n";
    return kExitUsage;
  }
  auto logger = spdlog::stderr_color_mt("rodd");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");

  if (!inspect_path.empty()) return inspect_checkpoint(inspect_path, std::cout);
  if (print_config) {
    return with_exit_codes([&] {
      rods::Params params = load_config(batch_command.config_path);
      try {
        if (batch_command.threads > 0) rods::set_param(params, "threads", rods::ParamValue{batch_command.threads});
        rods::validate(params);
      } catch (const rods::ParamError& err) {
        throw StartupError{kExitConfig, std::string("config: ") + err.what()};
      }
      std::cout << rods::params_to_toml(params);
      return kExitOk;
    });
  }
  if (!batch) return run_daemon(batch_command, daemon_options);
  if (!daemon_options.replay.empty()) return run_replay(batch_command, daemon_options.replay, std::cout);
  return run_batch_command(batch_command, std::cout);
}
