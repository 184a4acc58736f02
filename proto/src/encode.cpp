#include "rods/proto/encode.hpp"

namespace rods::proto {
namespace {

constexpr std::string_view kHead = R"({"jsonrpc":"2.0")";

}  // namespace

std::string encode_result(const Json& id, const Json& result) {
  std::string line(kHead);
  line += ",\"id\":" + dump_compact(id);
  line += ",\"result\":" + dump_compact(result);
  line += "}\n";
  return line;
}

std::string encode_error(const RpcError& error) {
  std::string line(kHead);
  line += ",\"id\":" + dump_compact(error.id);
  line += ",\"error\":{\"code\":" + std::to_string(error.code);
  line += ",\"message\":" + dump_compact(error.message);
  if (!error.data.is_null() && !error.data.is_discarded()) {
    line += ",\"data\":" + dump_compact(error.data);
  }
  line += "}}\n";
  return line;
}

std::string encode_notification(std::string_view method, const Json& params) {
  std::string line(kHead);
  line += ",\"method\":" + dump_compact(Json(std::string(method)));
  line += ",\"params\":" + dump_compact(params);
  line += "}\n";
  return line;
}

std::string encode_request(const Json& id, std::string_view method, const Json& params) {
  std::string line(kHead);
  line += ",\"id\":" + dump_compact(id);
  line += ",\"method\":" + dump_compact(Json(std::string(method)));
  if (!params.is_null() && !(params.is_object() && params.empty())) {
    line += ",\"params\":" + dump_compact(params);
  }
  line += "}\n";
  return line;
}

}  // namespace rods::proto
