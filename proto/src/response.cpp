#include "rods/proto/response.hpp"

#include <algorithm>

#include "json_text.hpp"
#include "rods/proto/limits.hpp"

namespace rods::proto {
namespace {

MalformedResponse malformed(std::string reason) {
  return MalformedResponse{"malformed message from the server: " + std::move(reason)};
}

bool only_members(const Json& object, std::initializer_list<const char*> allowed,
                  std::string* unknown) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    const std::string& key = it.key();  // not a structured binding: clang 14 cannot capture one
    if (std::none_of(allowed.begin(), allowed.end(),
                     [&](const char* name) { return key == name; })) {
      *unknown = key;
      return false;
    }
  }
  return true;
}

ServerMessage parse_notification(Json& document, const MethodTable& table) {
  std::string unknown;
  if (!only_members(document, {"jsonrpc", "method", "params"}, &unknown)) {
    return malformed("a notification has only jsonrpc, method and params; it has \"" + unknown +
                     "\"");
  }
  const Json& method = document["method"];
  if (!method.is_string()) return malformed("\"method\" of a notification must be a string");
  Notification notification;
  notification.method = method.get<std::string>();
  const MethodSpec* spec = table.find_notification(notification.method);
  if (spec == nullptr) {
    return malformed("unknown notification \"" + notification.method + "\"");
  }
  if (document.contains("params")) notification.params = std::move(document["params"]);
  if (auto violation = validate(spec->params, notification.params)) {
    return malformed("notification \"" + notification.method + "\": " + violation->message);
  }
  return notification;
}

}  // namespace

ServerMessage parse_response(std::string_view line, const MethodTable& table) {
  auto parsed = detail::parse_json_text(line, kMaxJsonDepth);
  if (auto* error = std::get_if<RpcError>(&parsed)) return malformed(error->message);
  Json& document = std::get<Json>(parsed);
  if (!document.is_object()) return malformed("a message must be a JSON object");
  if (document.value("jsonrpc", Json()) != "2.0") {
    return malformed("\"jsonrpc\" must be \"2.0\"");
  }
  if (document.contains("method")) return parse_notification(document, table);

  std::string unknown;
  if (!only_members(document, {"jsonrpc", "id", "result", "error"}, &unknown)) {
    return malformed("a reply has only jsonrpc, id and result or error; it has \"" + unknown +
                     "\"");
  }
  const auto id = document.find("id");
  if (id == document.end()) return malformed("a reply must carry the request's \"id\"");
  if (!(id->is_number_integer() || id->is_string() || id->is_null())) {
    return malformed("\"id\" must be an integer, a string or null");
  }
  const bool has_result = document.contains("result");
  const bool has_error = document.contains("error");
  if (has_result == has_error) {
    return malformed("a reply must have exactly one of \"result\" or \"error\"");
  }

  Response response;
  response.id = *id;
  if (has_result) {
    response.result = std::move(document["result"]);
    return response;
  }
  Json& error = document["error"];
  if (!error.is_object()) return malformed("\"error\" must be an object");
  if (!only_members(error, {"code", "message", "data"}, &unknown)) {
    return malformed("\"error\" has only code, message and data; it has \"" + unknown + "\"");
  }
  const auto code = error.find("code");
  const auto message = error.find("message");
  if (code == error.end() || !code->is_number_integer()) {
    return malformed("\"error.code\" must be an integer");
  }
  if (message == error.end() || !message->is_string()) {
    return malformed("\"error.message\" must be a string");
  }
  RpcError rpc_error;
  rpc_error.code = code->get<int>();
  rpc_error.message = message->get<std::string>();
  if (const auto data = error.find("data"); data != error.end()) rpc_error.data = *data;
  rpc_error.id = response.id;
  response.error = std::move(rpc_error);
  return response;
}

}  // namespace rods::proto
