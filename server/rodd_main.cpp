// rodd: the rods daemon. In batch mode (--batch --until T) it runs one colony to time T and
// prints `state_hash=<hex>` as its last line.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <iostream>

#include "batch_runner.hpp"
#include "rods/params.hpp"
#include "rods/world.hpp"

namespace {

// sysexits.h
constexpr int kExitUsage = 64;
constexpr int kExitConfig = 78;
constexpr int kExitSoftware = 70;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rodd: simulation daemon for proliferating rod-shaped cells in an open channel"};
  bool batch = false;
  double until = 0.0;
  std::string config_path;
  std::int64_t threads = 0;
  std::string log_level = "info";
  double progress_every = 5.0;
  bool print_config = false;
  app.add_flag("--batch", batch, "run to --until without serving the protocol, then exit");
  app.add_option("--until", until, "simulation time to reach in batch mode")->check(CLI::NonNegativeNumber);
  app.add_option("--config", config_path, "TOML file of parameters (defaults built in)");
  app.add_option("--threads", threads, "threads of the force loop (overrides the config)")
      ->check(CLI::Range(1, 256));
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.add_option("--progress-every", progress_every, "wall seconds between progress lines")
      ->check(CLI::PositiveNumber);
  app.add_flag("--print-config", print_config, "print the resolved parameters as TOML and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& err) {
    const int code = app.exit(err);
    return code == 0 ? 0 : kExitUsage;
  }
  auto logger = spdlog::stderr_color_mt("rodd");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");

  rods::Params params;
  try {
    if (!config_path.empty()) params = rods::params_from_toml_file(config_path);
    if (threads > 0) rods::set_param(params, "threads", rods::ParamValue{threads});
    rods::validate(params);
  } catch (const rods::ParamError& err) {
    spdlog::error("config: {}", err.what());
    return kExitConfig;
  }
  if (print_config) {
    std::cout << rods::params_to_toml(params);
    return 0;
  }
  if (!batch) {
    spdlog::error("the TCP daemon is not built yet; run with --batch --until T");
    return kExitUsage;
  }
  try {
    rods::World world(params);
    spdlog::info("{} rods, seed {}, dt {}, {} thread(s); running to t = {}",
                 world.state().rods.size(), params.seed, params.dt, params.threads, until);
    return rods::server::run_batch(world, {until, progress_every}, std::cout);
  } catch (const std::exception& err) {
    spdlog::error("{}", err.what());
    return kExitSoftware;
  }
}
