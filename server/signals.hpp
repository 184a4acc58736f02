// Signals of a running simulation. The handlers only store to `volatile sig_atomic_t` flags
// (async-signal-safe); the simulation thread reads them between steps:
//   SIGTERM, SIGINT, SIGHUP  checkpoint at the next step boundary, then exit 0 (SIGHUP: the
//                            terminal of `rodd ...` was closed; the run must not die unsaved)
//   SIGUSR1                  checkpoint at the next step boundary and go on
// A second SIGINT while stopping ends the process at once (exit 130); the previous checkpoint
// stays valid, and the files registered with remove_on_abort (the endpoint files, which would
// otherwise point clients at a dead rodd) are unlinked first.
#pragma once

#include <string>

namespace rods::server {

void install_signal_handlers();

// The signal that asked to stop (SIGTERM, SIGINT or SIGHUP), or 0.
int stop_signal();
// "SIGTERM", "SIGINT", "SIGHUP", or "stop request" for 0.
const char* stop_signal_name(int signo);
// True once per SIGUSR1 (signals arriving before the request is taken coalesce into one).
bool take_checkpoint_request();

// Registers a file for the impatient second SIGINT to unlink before it exits (at most 4; paths
// longer than 4095 bytes are ignored). Call before the file exists; not thread-safe.
void remove_on_abort(const std::string& path);

}  // namespace rods::server
