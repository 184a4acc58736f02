// JSON-RPC error objects and the catalogue of error codes (PROTOCOL.md, "Error codes").
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "rods/proto/json.hpp"

namespace rods::proto {

/// Every error code the protocol defines. -327xx/-326xx are JSON-RPC 2.0's own; -32000..-32099
/// is the application range (JSON-RPC's "server error" range), of which -32013.. are reserved.
enum class ErrorCode : int {
  kParseError = -32700,      // not JSON, NaN/Infinity, a number beyond double range
  kInvalidRequest = -32600,  // JSON, but not a JSON-RPC 2.0 request object
  kMethodNotFound = -32601,
  kInvalidParams = -32602,  // params do not match the method's schema
  kInternalError = -32603,
  kShuttingDown = -32000,
  kUnauthorized = -32001,
  kIncompatibleVersion = -32002,
  kNotSettable = -32003,
  kUnknownParameter = -32004,
  kOutOfRange = -32005,
  kScheduleConflict = -32006,
  kCheckpointFailed = -32007,
  kSimulationStopped = -32008,
  kLineTooLong = -32009,
  kTooManyClients = -32010,
  kIdleTimeout = -32011,
  kNotAvailable = -32012,
};

constexpr int to_int(ErrorCode code) {
  return static_cast<int>(code);
}

inline constexpr int kApplicationErrorFirst = -32099;  // lowest code of the application range
inline constexpr int kApplicationErrorLast = -32000;   // highest code of the application range

/// One row of the error catalogue; PROTOCOL.md's error table is checked against these rows.
struct ErrorInfo {
  ErrorCode code;
  std::string_view name;     // snake_case, e.g. "out_of_range"
  bool closes_connection;    // the server closes the connection after sending it
  std::string_view meaning;  // one line for humans
};

/// All codes, in the order PROTOCOL.md lists them.
std::span<const ErrorInfo> error_catalogue();

/// The catalogue row for `code`, or nullptr for a code the protocol does not define.
const ErrorInfo* find_error(int code);

/// A JSON-RPC error: what parse_request returns for a bad request, what a handler returns for a
/// refused command, and what parse_response yields for an error reply.
struct RpcError {
  int code = to_int(ErrorCode::kInternalError);
  std::string message;  // for humans: what was wrong and what to send instead
  Json data;            // null, or an object with some of: field, value, allowed, limit, byte
  Json id;              // id of the request it answers; null when that could not be read
  /// The offending request was a notification (no "id"): JSON-RPC 2.0 forbids any reply, so the
  /// server must drop this error instead of sending it.
  bool notification = false;
};

/// Builds an error reply; `data` null means no "data" member on the wire.
RpcError make_error(ErrorCode code, std::string message, Json data = nullptr, Json id = nullptr);

}  // namespace rods::proto
