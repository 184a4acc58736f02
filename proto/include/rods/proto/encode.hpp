// Encoding protocol messages: each function returns exactly one line, "\n"-terminated.
//
// Members are written in a fixed order (jsonrpc, id, method/result/error, params) so transcripts
// read well and diff cleanly. Non-finite doubles become null; invalid UTF-8 is replaced.
#pragma once

#include <string>
#include <string_view>

#include "rods/proto/error.hpp"
#include "rods/proto/json.hpp"

namespace rods::proto {

/// {"jsonrpc":"2.0","id":<id>,"result":<result>}\n
std::string encode_result(const Json& id, const Json& result);

/// {"jsonrpc":"2.0","id":<error.id>,"error":{"code":..,"message":..[,"data":..]}}\n
std::string encode_error(const RpcError& error);

/// {"jsonrpc":"2.0","method":<method>,"params":<params>}\n  (server -> client, no id)
std::string encode_notification(std::string_view method, const Json& params);

/// {"jsonrpc":"2.0","id":<id>,"method":<method>[,"params":<params>]}\n  (client -> server);
/// params is left out when null or an empty object.
std::string encode_request(const Json& id, std::string_view method,
                           const Json& params = Json::object());

}  // namespace rods::proto
