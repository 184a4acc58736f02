#include "rods/proto/request.hpp"

#include <algorithm>
#include <utility>

#include "json_text.hpp"
#include "rods/proto/limits.hpp"
#include "rods/proto/suggest.hpp"

namespace rods::proto {
namespace {

const std::vector<std::string> kEnvelopeMembers = {"id", "jsonrpc", "method", "params"};

const char* kExample = "{\"jsonrpc\":\"2.0\",\"id\":1,\"method\":\"status\"}";

std::string kind_of(const Json& value) {
  if (value.is_null()) return "null";
  if (value.is_boolean()) return "a boolean";
  if (value.is_number_integer()) return "an integer";
  if (value.is_number()) return "a number";
  if (value.is_string()) return "a string";
  if (value.is_array()) return "an array";
  return "an object";
}

// error.data.value echoes the offending value only while it is small: a reply must itself stay
// within the limits (an echoed 30-deep array would make the reply deeper than kMaxJsonDepth).
constexpr int kMaxEchoDepth = 8;
constexpr std::size_t kMaxEchoBytes = 1024;

int depth_of(const Json& value) {
  if (!value.is_structured()) return 0;
  int deepest = 0;
  for (const Json& element : value) deepest = std::max(deepest, depth_of(element));
  return deepest + 1;
}

bool small_enough_to_echo(const Json& value) {
  return depth_of(value) <= kMaxEchoDepth && dump_compact(value).size() <= kMaxEchoBytes;
}

// error.data for a problem with one envelope member.
Json member_data(const std::string& field, const Json* value, Json allowed = nullptr) {
  Json data = {{"field", field}};
  if (value != nullptr && small_enough_to_echo(*value)) data["value"] = *value;
  if (!allowed.is_null()) data["allowed"] = std::move(allowed);
  return data;
}

}  // namespace

RpcError error_for(const Request& request, ErrorCode code, std::string message, Json data) {
  RpcError error = make_error(code, std::move(message), std::move(data), request.reply_id());
  error.notification = request.is_notification();
  return error;
}

ParsedRequest parse_request(std::string_view line, const MethodTable& table) {
  auto parsed = detail::parse_json_text(line, kMaxJsonDepth);
  if (auto* error = std::get_if<RpcError>(&parsed)) return std::move(*error);
  Json& document = std::get<Json>(parsed);

  if (!document.is_object()) {
    if (document.is_array()) {
      return make_error(ErrorCode::kInvalidRequest,
                        "batch requests (a JSON array) are not supported; send each request as "
                        "its own object on its own line");
    }
    return make_error(
        ErrorCode::kInvalidRequest,
        "a request must be a JSON object; got " + kind_of(document) + ". Send e.g. " + kExample);
  }

  // The id first, so that every later error can carry it.
  Request request;
  if (const auto it = document.find("id"); it != document.end()) {
    if (!(it->is_number_integer() || it->is_string() || it->is_null())) {
      return make_error(ErrorCode::kInvalidRequest,
                        "\"id\" must be an integer, a string or null; got " + kind_of(*it) + " " +
                            dump_compact(*it),
                        member_data("id", &*it, Json{"integer", "string", "null"}));
    }
    request.id = *it;
  }
  const Json reply_id = request.reply_id();
  const auto invalid = [&](std::string message, Json data) {
    return make_error(ErrorCode::kInvalidRequest, std::move(message), std::move(data), reply_id);
  };

  const auto version = document.find("jsonrpc");
  if (version == document.end()) {
    return invalid("missing \"jsonrpc\": every request must carry \"jsonrpc\":\"2.0\"",
                   member_data("jsonrpc", nullptr, Json{"2.0"}));
  }
  if (*version != "2.0") {
    return invalid("\"jsonrpc\" must be the string \"2.0\"; got " + dump_compact(*version),
                   member_data("jsonrpc", &*version, Json{"2.0"}));
  }
  for (const auto& [key, value] : document.items()) {
    if (std::find(kEnvelopeMembers.begin(), kEnvelopeMembers.end(), key) ==
        kEnvelopeMembers.end()) {
      return invalid("unknown member \"" + key +
                         "\" in the request; allowed members: " + detail::join(kEnvelopeMembers) +
                         detail::did_you_mean(key, kEnvelopeMembers),
                     member_data(key, &value, Json(kEnvelopeMembers)));
    }
  }
  const auto method = document.find("method");
  if (method == document.end() || !method->is_string()) {
    const std::string problem = method == document.end()
                                    ? "missing \"method\""
                                    : "\"method\" must be a string; got " + kind_of(*method);
    return invalid(
        problem + ". Name one of: " + detail::join(table.names()),
        member_data("method", method == document.end() ? nullptr : &*method, Json(table.names())));
  }
  request.method = method->get<std::string>();

  // From here on the request is well formed, so a notification gets no reply even on error.
  const auto fail = [&](ErrorCode code, std::string message, Json data) -> ParsedRequest {
    return error_for(request, code, std::move(message), std::move(data));
  };
  const MethodSpec* spec = table.find(request.method);
  if (spec == nullptr) {
    return fail(ErrorCode::kMethodNotFound,
                "unknown method \"" + request.method + "\"" +
                    detail::did_you_mean(request.method, table.names()) +
                    "; available methods: " + detail::join(table.names()),
                member_data("method", &*method, Json(table.names())));
  }

  if (const auto params = document.find("params"); params != document.end()) {
    if (!params->is_object()) {
      return fail(ErrorCode::kInvalidParams,
                  "\"params\" must be an object of named params, e.g. {\"name\": \"mu\"}; got " +
                      kind_of(*params) + " (positional params are not supported)",
                  member_data("params", &*params, Json{"object"}));
    }
    request.params = std::move(*params);
  }
  if (auto violation = validate(spec->params, request.params)) {
    Json data = {{"field", violation->field}};
    if (!violation->value.is_discarded() && small_enough_to_echo(violation->value)) {
      data["value"] = violation->value;
    }
    if (!violation->allowed.is_null()) data["allowed"] = violation->allowed;
    return fail(ErrorCode::kInvalidParams,
                "invalid params for \"" + request.method + "\": " + violation->message,
                std::move(data));
  }
  apply_defaults(spec->params, request.params);
  return request;
}

}  // namespace rods::proto
