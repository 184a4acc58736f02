// An observables sample as JSON, every field, so the latest sample travels in the daemon's
// checkpoints (extension "daemon.sample") and `status` right after a restart shows the run's
// Q, σ and N_c instead of nothing (issue 14 item 11). Numbers round-trip exactly.
#pragma once

#include "rods/observables.hpp"
#include "rods/proto/json.hpp"

namespace rods::server {

inline constexpr const char* kDaemonSampleExtension = "daemon.sample";

proto::Json sample_to_json(const Observables& sample);
// Throws std::invalid_argument when the JSON is not a sample this build wrote.
Observables sample_from_json(const proto::Json& json);

}  // namespace rods::server
