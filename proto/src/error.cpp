#include "rods/proto/error.hpp"

#include <array>
#include <utility>

namespace rods::proto {
namespace {

// The order is PROTOCOL.md's; tests/proto checks that its table holds exactly these rows.
constexpr std::array kCatalogue = {
    ErrorInfo{
        ErrorCode::kParseError, "parse_error", false,
        "The line is not valid JSON (or holds NaN/Infinity or a number beyond double range)."},
    ErrorInfo{ErrorCode::kInvalidRequest, "invalid_request", false,
              "Valid JSON, but not a JSON-RPC 2.0 request object (or nested deeper than 32)."},
    ErrorInfo{ErrorCode::kMethodNotFound, "method_not_found", false, "No method of that name."},
    ErrorInfo{ErrorCode::kInvalidParams, "invalid_params", false,
              "The params do not match the method's schema."},
    ErrorInfo{ErrorCode::kInternalError, "internal_error", false,
              "A bug in the server; the request may or may not have taken effect."},
    ErrorInfo{ErrorCode::kShuttingDown, "shutting_down", true,
              "The server is shutting down and accepts no more commands."},
    ErrorInfo{ErrorCode::kUnauthorized, "unauthorized", true,
              "Authentication is required first, or the token is wrong."},
    ErrorInfo{ErrorCode::kIncompatibleVersion, "incompatible_version", true,
              "The client's protocol_version is not one the server speaks."},
    ErrorInfo{ErrorCode::kNotSettable, "not_settable", false,
              "The parameter exists but cannot be changed while the simulation runs."},
    ErrorInfo{ErrorCode::kUnknownParameter, "unknown_parameter", false,
              "No simulation parameter of that name."},
    ErrorInfo{ErrorCode::kOutOfRange, "out_of_range", false,
              "A value is outside the range the simulation accepts for it."},
    ErrorInfo{ErrorCode::kScheduleConflict, "schedule_conflict", false,
              "The requested step or time is in the past, or clashes with a pending change."},
    ErrorInfo{ErrorCode::kCheckpointFailed, "checkpoint_failed", false,
              "Writing the checkpoint failed; the previous checkpoints are intact."},
    ErrorInfo{ErrorCode::kSimulationStopped, "simulation_stopped", false,
              "The simulation stopped on an error; only reads and shutdown are accepted."},
    ErrorInfo{ErrorCode::kLineTooLong, "line_too_long", true,
              "The request line is longer than 65536 bytes."},
    ErrorInfo{ErrorCode::kTooManyClients, "too_many_clients", true,
              "The server already has 64 clients connected."},
    ErrorInfo{ErrorCode::kIdleTimeout, "idle_timeout", true,
              "The session sent nothing for the idle timeout."},
    ErrorInfo{ErrorCode::kNotAvailable, "not_available", false,
              "The data asked for does not exist yet (no observables sample so far)."},
};

}  // namespace

std::span<const ErrorInfo> error_catalogue() {
  return kCatalogue;
}

const ErrorInfo* find_error(int code) {
  for (const ErrorInfo& info : kCatalogue) {
    if (to_int(info.code) == code) return &info;
  }
  return nullptr;
}

RpcError make_error(ErrorCode code, std::string message, Json data, Json id) {
  RpcError error;
  error.code = to_int(code);
  error.message = std::move(message);
  error.data = std::move(data);
  error.id = std::move(id);
  return error;
}

}  // namespace rods::proto
