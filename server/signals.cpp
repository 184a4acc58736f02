#include "signals.hpp"

#include <unistd.h>

#include <array>
#include <csignal>
#include <cstring>

namespace rods::server {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
volatile std::sig_atomic_t g_checkpoint_requested = 0;

// Fixed buffers: the handler may only call async-signal-safe functions (unlink, _exit).
std::array<std::array<char, 4096>, 4> g_abort_files{};
volatile std::sig_atomic_t g_abort_file_count = 0;

extern "C" void on_stop(int signo) {
  if (signo == SIGINT && g_stop_signal != 0) {  // impatient second Ctrl-C
    for (std::sig_atomic_t k = 0; k < g_abort_file_count; ++k) ::unlink(g_abort_files[k].data());
    _exit(130);
  }
  g_stop_signal = signo;
}

extern "C" void on_checkpoint(int /*signo*/) { g_checkpoint_requested = 1; }

void install(int signo, void (*handler)(int)) {
  struct sigaction action {};
  action.sa_handler = handler;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // the writer thread's I/O is not interrupted
  sigaction(signo, &action, nullptr);
}

}  // namespace

void install_signal_handlers() {
  install(SIGTERM, on_stop);
  install(SIGINT, on_stop);
  install(SIGHUP, on_stop);
  install(SIGUSR1, on_checkpoint);
}

int stop_signal() { return g_stop_signal; }

const char* stop_signal_name(int signo) {
  switch (signo) {
    case SIGTERM: return "SIGTERM";
    case SIGINT: return "SIGINT";
    case SIGHUP: return "SIGHUP";
    default: return "stop request";
  }
}

bool take_checkpoint_request() {
  if (g_checkpoint_requested == 0) return false;
  g_checkpoint_requested = 0;
  return true;
}

void remove_on_abort(const std::string& path) {
  const std::sig_atomic_t k = g_abort_file_count;
  if (k >= static_cast<std::sig_atomic_t>(g_abort_files.size()) || path.size() >= g_abort_files[0].size()) return;
  std::memcpy(g_abort_files[k].data(), path.c_str(), path.size() + 1);
  g_abort_file_count = k + 1;  // published after the bytes, so the handler never reads half a path
}

}  // namespace rods::server
