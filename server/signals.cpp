#include "signals.hpp"

#include <unistd.h>

#include <csignal>

namespace rods::server {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
volatile std::sig_atomic_t g_checkpoint_requested = 0;

extern "C" void on_stop(int signo) {
  if (signo == SIGINT && g_stop_signal != 0) _exit(130);  // impatient second Ctrl-C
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
  install(SIGUSR1, on_checkpoint);
}

int stop_signal() { return g_stop_signal; }

bool take_checkpoint_request() {
  if (g_checkpoint_requested == 0) return false;
  g_checkpoint_requested = 0;
  return true;
}

}  // namespace rods::server
