// Parsing one server line (the client side of the codec): a reply or a notification.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "rods/proto/error.hpp"
#include "rods/proto/json.hpp"
#include "rods/proto/method_table.hpp"

namespace rods::proto {

/// A reply to a request: exactly one of result / error is set.
struct Response {
  Json id;  // the id of the request it answers (null for errors about unreadable requests)
  std::optional<Json> result;
  std::optional<RpcError> error;

  bool ok() const { return result.has_value(); }
};

/// A server-to-client notification, e.g. "observables"; params checked against its schema.
struct Notification {
  std::string method;
  Json params = Json::object();
};

/// The line is not a valid protocol message from a server: not JSON, not JSON-RPC 2.0, both or
/// neither of result/error, an unknown notification... rodctl exits 76 (server/exit_codes.hpp).
struct MalformedResponse {
  std::string reason;  // for humans, e.g. "a reply must have exactly one of result or error"
};

using ServerMessage = std::variant<Response, Notification, MalformedResponse>;

/// Parses one line from the server (without its "\n"). Applies the same depth and NaN checks as
/// parse_request; validates notification params against `table`. A result is not checked
/// against its method's schema here (the reply alone does not name the method): a client that
/// wants that calls MethodSpec::check_result. Never throws except std::bad_alloc.
ServerMessage parse_response(std::string_view line,
                             const MethodTable& table = MethodTable::builtin());

}  // namespace rods::proto
