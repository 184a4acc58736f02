// Signals of a running simulation. The handlers only store to `volatile sig_atomic_t` flags
// (async-signal-safe); the simulation thread reads them between steps:
//   SIGTERM, SIGINT  checkpoint at the next step boundary, then exit 0
//   SIGUSR1          checkpoint at the next step boundary and go on
// A second SIGINT while stopping ends the process at once (exit 130); the previous checkpoint
// stays valid.
#pragma once

namespace rods::server {

void install_signal_handlers();

// The signal that asked to stop (SIGTERM or SIGINT), or 0.
int stop_signal();
// True once per SIGUSR1 (signals arriving before the request is taken coalesce into one).
bool take_checkpoint_request();

}  // namespace rods::server
