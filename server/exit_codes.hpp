// Exit codes of rodd (sysexits.h), so job scripts can tell what to do next.
#pragma once

namespace rods::server {

inline constexpr int kExitOk = 0;            // done, or stopped by SIGTERM/SIGINT after a checkpoint
inline constexpr int kExitUsage = 64;        // bad command line
inline constexpr int kExitDataError = 65;    // a checkpoint is damaged, foreign or from a newer rods
inline constexpr int kExitNoInput = 66;      // a checkpoint or config file is missing or unreadable
inline constexpr int kExitSoftware = 70;     // the simulation stopped on an error
inline constexpr int kExitCantCreate = 73;   // data directory or checkpoint cannot be written
inline constexpr int kExitTempFail = 75;     // --max-walltime reached; checkpoint written: resubmit
inline constexpr int kExitConfig = 78;       // invalid parameters or a config that contradicts the run

}  // namespace rods::server
