#include "rods/proto/encode.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "rods/proto/limits.hpp"
#include "rods/proto/request.hpp"
#include "rods/proto/response.hpp"

namespace rods::proto {
namespace {

std::string without_newline(const std::string& line) {
  EXPECT_FALSE(line.empty());
  EXPECT_EQ(line.back(), '\n');
  EXPECT_EQ(line.find('\n'), line.size() - 1) << "more than one line: " << line;
  return line.substr(0, line.size() - 1);
}

Response reply(const ServerMessage& message) {
  if (const auto* bad = std::get_if<MalformedResponse>(&message)) {
    ADD_FAILURE() << bad->reason;
  } else if (std::holds_alternative<Notification>(message)) {
    ADD_FAILURE() << "expected a reply, got a notification";
  } else {
    return std::get<Response>(message);
  }
  return {};
}

TEST(Encode, ResultIsOneLineWithFixedMemberOrder) {
  const std::string line = encode_result(3, Json{{"time", 1.5}, {"step", 10}});
  EXPECT_EQ(line, "{\"jsonrpc\":\"2.0\",\"id\":3,\"result\":{\"step\":10,\"time\":1.5}}\n");
}

TEST(Encode, ErrorOmitsDataWhenNull) {
  EXPECT_EQ(encode_error(make_error(ErrorCode::kMethodNotFound, "no such method", nullptr, "a")),
            "{\"jsonrpc\":\"2.0\",\"id\":\"a\",\"error\":{\"code\":-32601,\"message\":\"no such "
            "method\"}}\n");
  EXPECT_EQ(encode_error(make_error(ErrorCode::kInvalidParams, "bad", Json{{"field", "x"}}, 1)),
            "{\"jsonrpc\":\"2.0\",\"id\":1,\"error\":{\"code\":-32602,\"message\":\"bad\","
            "\"data\":{\"field\":\"x\"}}}\n");
}

TEST(Encode, NotificationAndRequest) {
  EXPECT_EQ(encode_notification("observables", Json{{"step", 1}, {"time", 0.5}, {"dropped", 0}}),
            "{\"jsonrpc\":\"2.0\",\"method\":\"observables\",\"params\":{\"dropped\":0,\"step\":1,"
            "\"time\":0.5}}\n");
  EXPECT_EQ(encode_request(1, "status"), "{\"jsonrpc\":\"2.0\",\"id\":1,\"method\":\"status\"}\n");
  EXPECT_EQ(
      encode_request("q", "query", Json{{"what", "all"}}),
      "{\"jsonrpc\":\"2.0\",\"id\":\"q\",\"method\":\"query\",\"params\":{\"what\":\"all\"}}\n");
}

TEST(Encode, NewlinesInsideStringsStayEscaped) {
  const std::string line =
      encode_error(make_error(ErrorCode::kInternalError, "two\nlines", nullptr, 1));
  EXPECT_NE(without_newline(line).find("two\\nlines"), std::string::npos);
}

TEST(Encode, NonFiniteDoublesBecomeNull) {
  const Json result = {{"Q", std::nan("")},
                       {"x", std::numeric_limits<double>::infinity()},
                       {"step", 0},
                       {"time", 0.0}};
  const std::string line = encode_result(1, result);
  EXPECT_NE(line.find("\"Q\":null"), std::string::npos) << line;
  EXPECT_NE(line.find("\"x\":null"), std::string::npos) << line;
  EXPECT_TRUE(reply(parse_response(without_newline(line))).ok());
}

TEST(Encode, InvalidUtf8IsReplacedNotThrown) {
  RpcError error =
      make_error(ErrorCode::kUnknownParameter, "unknown parameter \"\xff\"", nullptr, 1);
  std::string line;
  ASSERT_NO_THROW(line = encode_error(error));
  EXPECT_NE(line.find("\xEF\xBF\xBD"), std::string::npos);  // U+FFFD
  EXPECT_TRUE(std::holds_alternative<Response>(parse_response(without_newline(line))));
}

TEST(RoundTrip, RequestThroughEncodeAndParse) {
  const Json params = {{"action", "add"},
                       {"items", {{{"name", "mu"}, {"value", 0.15}, {"at_time", 1500}}}}};
  for (const Json& id : {Json(1), Json("abc"), Json(nullptr), Json(-9007199254740993)}) {
    const ParsedRequest parsed =
        parse_request(without_newline(encode_request(id, "schedule", params)));
    ASSERT_TRUE(std::holds_alternative<Request>(parsed)) << std::get<RpcError>(parsed).message;
    const Request& request = std::get<Request>(parsed);
    EXPECT_EQ(request.method, "schedule");
    EXPECT_EQ(request.params, params);
    ASSERT_TRUE(request.id.has_value());
    EXPECT_EQ(*request.id, id);
  }
}

TEST(RoundTrip, ResultThroughEncodeAndParse) {
  const Json result = {
      {"state", "paused"}, {"previous_state", "running"}, {"step", 120250}, {"time", 24.05}};
  const Response response = reply(parse_response(without_newline(encode_result("p", result))));
  EXPECT_EQ(response.id, "p");
  ASSERT_TRUE(response.ok());
  EXPECT_EQ(*response.result, result);
  EXPECT_FALSE(response.error.has_value());
}

TEST(RoundTrip, ErrorThroughEncodeAndParse) {
  const RpcError sent =
      make_error(ErrorCode::kOutOfRange, "mu = -0.1 is out of range",
                 Json{{"field", "value"}, {"value", -0.1}, {"allowed", {{"minimum", 0}}}}, 7);
  const Response response = reply(parse_response(without_newline(encode_error(sent))));
  ASSERT_FALSE(response.ok());
  ASSERT_TRUE(response.error.has_value());
  EXPECT_EQ(response.id, 7);
  EXPECT_EQ(response.error->code, sent.code);
  EXPECT_EQ(response.error->message, sent.message);
  EXPECT_EQ(response.error->data, sent.data);
  EXPECT_EQ(response.error->id, 7);
}

TEST(RoundTrip, NotificationThroughEncodeAndParse) {
  const Json params = {{"step", 175000}, {"time", 35.0}, {"dropped", 0}, {"Q", 0.9}};
  const ServerMessage message =
      parse_response(without_newline(encode_notification("observables", params)));
  ASSERT_TRUE(std::holds_alternative<Notification>(message));
  EXPECT_EQ(std::get<Notification>(message).method, "observables");
  EXPECT_EQ(std::get<Notification>(message).params, params);
}

TEST(ParseResponse, MalformedServerOutputIsADistinctOutcome) {
  const std::vector<std::string> bad = {
      "",
      "hello",
      "[1]",
      R"({"id":1,"result":{}})",
      R"({"jsonrpc":"1.0","id":1,"result":{}})",
      R"({"jsonrpc":"2.0","result":{}})",
      R"({"jsonrpc":"2.0","id":1})",
      R"({"jsonrpc":"2.0","id":1,"result":{},"error":{"code":1,"message":"x"}})",
      R"({"jsonrpc":"2.0","id":1,"error":{"message":"x"}})",
      R"({"jsonrpc":"2.0","id":1,"error":{"code":"-32601","message":"x"}})",
      R"({"jsonrpc":"2.0","id":1,"error":{"code":-32601}})",
      R"({"jsonrpc":"2.0","id":1,"error":{"code":-32601,"message":"x","extra":1}})",
      R"({"jsonrpc":"2.0","id":1,"error":"oops"})",
      R"({"jsonrpc":"2.0","id":true,"result":{}})",
      R"({"jsonrpc":"2.0","id":1,"result":{},"extra":1})",
      R"({"jsonrpc":"2.0","id":1,"result":{"Q":NaN}})",
      R"({"jsonrpc":"2.0","method":"gossip","params":{}})",
      R"({"jsonrpc":"2.0","method":"observables","params":{"time":1.0,"dropped":0}})",
      R"({"jsonrpc":"2.0","method":"observables","params":{"step":"1","time":1.0,"dropped":0}})",
      R"({"jsonrpc":"2.0","id":1,"method":"observables","params":{"step":1,"time":1.0,"dropped":0}})",
      std::string(100, '[') + std::string(100, ']'),
  };
  for (const std::string& line : bad) {
    const ServerMessage message = parse_response(line);
    ASSERT_TRUE(std::holds_alternative<MalformedResponse>(message)) << line;
    EXPECT_NE(std::get<MalformedResponse>(message).reason.find("malformed"), std::string::npos);
  }
}

TEST(ParseResponse, AcceptsAnErrorAboutAnUnreadableRequest) {
  const Response response = reply(parse_response(
      R"({"jsonrpc":"2.0","id":null,"error":{"code":-32700,"message":"malformed JSON"}})"));
  EXPECT_TRUE(response.id.is_null());
  ASSERT_TRUE(response.error.has_value());
  EXPECT_EQ(response.error->code, -32700);
  EXPECT_TRUE(response.error->data.is_null());
}

TEST(ParseResponse, IgnoresUnknownResultMembers) {
  // Versioning: a newer server may add result members; clients ignore them.
  const Response response = reply(parse_response(
      R"({"jsonrpc":"2.0","id":1,"result":{"step":1,"time":0.1,"brand_new":true}})"));
  EXPECT_TRUE(response.ok());
}

}  // namespace
}  // namespace rods::proto
