// Parsing one client line into a validated request (the server side of the codec).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "rods/proto/error.hpp"
#include "rods/proto/json.hpp"
#include "rods/proto/method_table.hpp"

namespace rods::proto {

/// A request that passed every codec check: well-formed JSON-RPC 2.0, a known method, params
/// valid against the method's schema, defaults filled in.
struct Request {
  /// The request id (an integer, a string or null); nullopt for a notification, which must get
  /// no reply at all.
  std::optional<Json> id;
  std::string method;
  /// Always an object. Validated, integers normalized (10.0 -> 10), and every param with a
  /// schema default present, so handlers never repeat the defaults.
  Json params = Json::object();

  bool is_notification() const { return !id.has_value(); }
  /// The id a reply carries (null for a notification, which gets no reply anyway).
  Json reply_id() const { return id.value_or(nullptr); }
};

/// Either a request to dispatch or the error to send back (unless error.notification is set).
using ParsedRequest = std::variant<Request, RpcError>;

/// Parses one line (without its "\n"). In order: nesting depth and NaN/Infinity on the raw text
/// (before any DOM exists), JSON syntax and duplicate member names, the JSON-RPC envelope
/// (object, "jsonrpc": "2.0", id type, no unknown members, "method" a string), the method name
/// against `table`, then params against the method's schema. The first failure is returned, with
/// the request id when it could be read. Never throws except std::bad_alloc.
ParsedRequest parse_request(std::string_view line,
                            const MethodTable& table = MethodTable::builtin());

/// An error reply to `request`: carries its id, and is marked as not-to-be-sent when the
/// request was a notification.
RpcError error_for(const Request& request, ErrorCode code, std::string message,
                   Json data = nullptr);

}  // namespace rods::proto
