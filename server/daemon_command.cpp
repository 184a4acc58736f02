#include "daemon_command.hpp"
#include "rods/build_id.hpp"

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <memory>
#include <optional>

#include "browser_view.hpp"
#include "checkpoint_writer.hpp"
#include "cli_numbers.hpp"
#include "daemon_record.hpp"
#include "data_dir.hpp"
#include "endpoint.hpp"
#include "exit_codes.hpp"
#include "journal.hpp"
#include "listener.hpp"
#include "record_segment.hpp"
#include "request_handler.hpp"
#include "run_start.hpp"
#include "rods/recorder.hpp"
#include "rods/world.hpp"
#include "signals.hpp"
#include "sim_runner.hpp"
#include "tcp_server.hpp"

namespace rods::server {
namespace fs = std::filesystem;
namespace {

int serve(const RunCommand& c, const DaemonOptions& d) {
  const auto started = std::chrono::steady_clock::now();
  if (c.data_dir.empty()) {
    throw StartupError{kExitUsage, "the daemon needs --data-dir: the directory where it writes "
                                   "rodd.endpoint, checkpoints and the command journal (e.g. rodd --data-dir run)"};
  }
  check_restart_option(c);
  check_environment();
  if (!c.set.empty()) {
    throw StartupError{kExitUsage, "--set is for --batch runs; steer the daemon with `rodctl set NAME "
                                   "VALUE --at-time T` or `rodctl cycle`"};
  }
  if (d.port < 0 || d.port > 65535) throw StartupError{kExitUsage, "--port must be in [0, 65535]"};
  const Params config = load_config(c.config_path);
  auto dir = std::make_unique<DataDir>(c.data_dir, c.keep_checkpoints);
  // Listen before the run is set up: a start that cannot listen writes nothing into DIR.
  asio::io_context io;
  std::optional<asio::ip::tcp::acceptor> acceptor;
  try {
    acceptor.emplace(listen_on(io, d.bind, static_cast<unsigned short>(d.port)));
  } catch (const std::exception& err) {
    throw StartupError{kExitUnavailable, "cannot listen on " + d.bind + ":" + std::to_string(d.port) + ": " +
                                     err.what() + "; choose another --bind or --port (0 picks a free one)"};
  }
  std::optional<asio::ip::tcp::acceptor> http_acceptor;
  if (d.http.enabled()) {
    try {
      http_acceptor.emplace(listen_for_browsers(io, d.bind, d.http));
    } catch (const std::exception& err) {
      throw StartupError{kExitUnavailable, "cannot listen on " + d.bind + ":" + std::to_string(d.http.port) +
                                               " for the browser view: " + err.what() + "; choose another --http-port"};
    }
  }
  const bool auth = !acceptor->local_endpoint().address().is_loopback();
  RunStart start = resolve_run_start(c, dir.get(), config, "rodctl set");
  World& world = *start.world;

  // The journal: its part after the checkpoint belongs to an abandoned branch of the run.
  std::unique_ptr<Journal> journal;
  try {
    journal = std::make_unique<Journal>(dir->path() + "/journal.jsonl");
    const std::string suffix = std::to_string(world.state().step) + "-" + std::to_string(::getpid());
    std::string aside;
    if (start.source.empty()) aside = journal->truncate_to(0, 0, suffix);
    else if (start.journal) aside = journal->continue_from(*start.journal, suffix);
    else if (start.has_daemon_state && start.state.journal_entries > 0)
      aside = journal->truncate_to(start.state.journal_bytes, start.state.journal_entries, suffix);
    if (!aside.empty()) spdlog::warn("journal entries after the restart point moved to {}", aside);
    if (start.source.empty()) {
      journal->append({{"op", "start"}, {"step", 0}, {"time", 0.0}, {"seed", world.params().seed},
                       {"config", fs::absolute(dir->run_params_path()).string()}, {"build", std::string(rods::build_id())}});
    } else {
      journal->append({{"op", "restart"}, {"step", world.state().step}, {"time", world.state().time},
                       {"from", start.source}, {"build", std::string(rods::build_id())}});
    }
  } catch (const std::runtime_error& err) {
    throw StartupError{kExitCantCreate, err.what()};
  }

  std::string token;
  if (auth) {
    try {
      token = create_token_file(dir->path());
    } catch (const std::runtime_error& err) {
      throw StartupError{kExitCantCreate, err.what()};
    }
    spdlog::warn("listening on {} (not loopback): clients must send auth with the token in {}/token",
                 d.bind, dir->path());
  }

  log_run_start(start, (start.state.paused || d.start_paused) ? "paused" : "running");

  RunnerOptions ro;
  ro.progress_every_s = c.progress_every_s;
  ro.autosave_every = c.autosave_every;
  ro.started = started;
  ro.stop_after_s = wall_time_limit_s(c);
  ro.start_paused = d.start_paused;
  if (c.until > 0) ro.pause_at = c.until;

  // The HDF5 record: a new segment from this boundary (rods/recorder.hpp).
  std::unique_ptr<DaemonRecord> record;
  try {
    record = std::make_unique<DaemonRecord>(
        open_record_segment(dir->path(), start.source, c.record_flush_every_s, world, start.recorder_cursor),
        dir->path(), c.record_flush_every_s);
  } catch (const RecorderError& err) {
    throw StartupError{kExitCantCreate, err.what()};
  }

  CheckpointWriter writer(dir->checkpoints());
  SimRunner runner(std::move(world), ro, &writer, journal.get(), std::move(start.state));
  DaemonRecord* rec = record.get();
  runner.add_extensions([rec](std::map<std::string, std::string>& extensions) {
    extensions[kRecorderExtension] = rec->flush_for_checkpoint();
  });
  runner.on_journal([rec](std::int64_t step, double time, const std::string& line) {
    rec->record_command(step, time, line);
  });

  HandlerConfig hc;
  hc.auth_required = auth;
  hc.token = token;
  hc.idle_timeout_s = d.idle_timeout_s;
  hc.max_clients = d.max_clients;
  RequestHandler handler(runner, hc);
  std::unique_ptr<BrowserView> view;
  if (http_acceptor) {
    view = std::make_unique<BrowserView>(io, handler, std::move(*http_acceptor), d.http, d.write_timeout_s);
  }
  BrowserView* viewed = view.get();
  runner.after_step([rec, viewed](const World& w) {
    rec->after_step(w);
    if (viewed) viewed->after_step(w);
  });

  SessionLimits limits;
  limits.idle_timeout_s = d.idle_timeout_s;
  limits.write_timeout_s = d.write_timeout_s;
  limits.auth_timeout_s = d.auth_timeout_s;
  auto server = std::make_unique<TcpServer>(io, handler, std::move(*acceptor), d.max_clients, limits,
                                            d.max_unauthenticated);
  runner.on_publish([&server](const std::shared_ptr<const Snapshot>& s) { server->publish(s); });
  runner.on_exit([&server, viewed] {
    server->shut_down();
    if (viewed) viewed->shut_down();
  });

  std::signal(SIGPIPE, SIG_IGN);
  install_signal_handlers();
  for (const std::string& path : endpoint_file_paths(dir->path())) remove_on_abort(path);
  server->start();
  if (view) view->start();
  std::string endpoint_path;
  try {
    endpoint_path = write_endpoint_files(dir->path(), {server->host(), server->port(), auth,
                                                       view ? int(view->port()) : -1});
  } catch (const std::runtime_error& err) {
    throw StartupError{kExitCantCreate, err.what()};
  }
  runner.start();
  spdlog::info("listening on {}:{} (protocol {}, endpoint file {}); stop with rodctl shutdown or SIGTERM",
               server->host(), server->port(), proto::kProtocolVersion, endpoint_path);
  if (view) {
    spdlog::info("browser view on http://{}:{}/{}", server->host(), view->port(),
                 d.http.read_only ? " (read-only)" : "");
  }
  notify_systemd("READY=1\nSTATUS=listening on " + server->host() + ":" + std::to_string(server->port()));

  for (;;) {
    try {
      io.run();
      break;
    } catch (const std::exception& err) {
      spdlog::error("io thread: {} (serving goes on)", err.what());  // a bug; never the run's end
    }
  }
  notify_systemd("STOPPING=1");
  runner.request_stop();  // when io ended first (it never should)
  const int code = runner.join();
  record->close();
  remove_endpoint_files(dir->path());
  spdlog::info("rodd exits with status {}", code);
  return code;
}

}  // namespace

void add_daemon_options(CLI::App& app, DaemonOptions& d) {
  app.add_option("--bind", d.bind,
                 "daemon: address to listen on; anything but loopback requires clients to send "
                 "the token written to DATA_DIR/token")
      ->capture_default_str();
  app.add_option("--port", d.port, "daemon: TCP port (0 picks a free one; see DATA_DIR/rodd.endpoint)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  app.add_flag("--paused", d.start_paused, "daemon: start paused (a restart keeps the run's own state)");
  app.add_option("--idle-timeout", d.idle_timeout_s, "daemon: seconds after which a silent client is closed")
      ->capture_default_str()
      ->check(rods::cli::positive_decimal());
  app.add_option("--write-timeout", d.write_timeout_s,
                 "daemon: seconds a reply may take to reach a client before it is disconnected")
      ->capture_default_str()
      ->check(rods::cli::positive_decimal());
  app.add_option("--max-clients", d.max_clients, "daemon: most simultaneous connections")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  app.add_option("--auth-timeout", d.auth_timeout_s,
                 "daemon, off loopback: seconds a new connection has to send auth")
      ->capture_default_str()
      ->check(rods::cli::positive_decimal());
  app.add_option("--max-unauthenticated", d.max_unauthenticated,
                 "daemon, off loopback: most connections waiting to authenticate at once")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  app.add_option("--replay", d.replay,
                 "with --batch: replay a daemon's command journal (DATA_DIR/journal.jsonl) from "
                 "--config (default: run.toml beside it) and print the state hash");
  add_http_options(app, d.http);
}

int run_daemon(const RunCommand& run, const DaemonOptions& daemon) {
  return with_exit_codes([&] { return serve(run, daemon); });
}

}  // namespace rods::server
