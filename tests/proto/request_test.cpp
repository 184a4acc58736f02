#include "rods/proto/request.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>

#include "rods/proto/encode.hpp"
#include "rods/proto/limits.hpp"
#include "rods/proto/method_table.hpp"
#include "rods/proto/response.hpp"

namespace rods::proto {
namespace {

Request accepted(const ParsedRequest& parsed) {
  if (const auto* error = std::get_if<RpcError>(&parsed)) {
    ADD_FAILURE() << "expected a request, got error " << error->code << ": " << error->message;
    return {};
  }
  return std::get<Request>(parsed);
}

RpcError rejected(const ParsedRequest& parsed) {
  if (const auto* error = std::get_if<RpcError>(&parsed)) return *error;
  ADD_FAILURE() << "expected an error, got a request for " << std::get<Request>(parsed).method;
  return {};
}

std::string nested_arrays(int depth, const std::string& leaf = "1") {
  return std::string(static_cast<std::size_t>(depth), '[') + leaf +
         std::string(static_cast<std::size_t>(depth), ']');
}

// A get request whose "name" param holds `value` verbatim; the request object is depth 1 and
// params depth 2, so `value` starts at depth 3.
std::string get_with_name(const std::string& value) {
  return R"({"jsonrpc":"2.0","id":1,"method":"get","params":{"name":)" + value + "}}";
}

TEST(ParseRequest, AcceptsAValidRequestWithEveryIdKind) {
  const Request numbered = accepted(parse_request(R"({"jsonrpc":"2.0","id":7,"method":"status"})"));
  EXPECT_EQ(numbered.method, "status");
  ASSERT_TRUE(numbered.id.has_value());
  EXPECT_EQ(*numbered.id, 7);
  EXPECT_EQ(numbered.params, Json::object());
  EXPECT_FALSE(numbered.is_notification());

  const Request named = accepted(parse_request(R"({"jsonrpc":"2.0","id":"x-1","method":"pause"})"));
  EXPECT_EQ(named.reply_id(), "x-1");

  const Request null_id =
      accepted(parse_request(R"({"jsonrpc":"2.0","id":null,"method":"pause"})"));
  ASSERT_TRUE(null_id.id.has_value());  // present and null: a request, not a notification
  EXPECT_TRUE(null_id.id->is_null());
  EXPECT_FALSE(null_id.is_notification());

  const Request note = accepted(parse_request(R"({"jsonrpc":"2.0","method":"pause"})"));
  EXPECT_TRUE(note.is_notification());
}

TEST(ParseRequest, DepthLimitIsExactlyThirtyTwo) {
  ASSERT_EQ(kMaxJsonDepth, 32);
  // 30 arrays inside params: depth 32, passes the depth check and fails the schema instead.
  const RpcError at_limit = rejected(parse_request(get_with_name(nested_arrays(30))));
  EXPECT_EQ(at_limit.code, to_int(ErrorCode::kInvalidParams));
  EXPECT_EQ(at_limit.data["field"], "name");
  // 31 arrays: depth 33.
  const RpcError over = rejected(parse_request(get_with_name(nested_arrays(31))));
  EXPECT_EQ(over.code, to_int(ErrorCode::kInvalidRequest));
  EXPECT_EQ(over.data["limit"], 32);
  EXPECT_NE(over.message.find("deeper than 32"), std::string::npos) << over.message;
}

TEST(ParseRequest, DepthIsCheckedOnTheRawTextBeforeParsing) {
  // 60000 unclosed brackets: a parser would report the end of input at byte 60000; the
  // pre-scan stops at the 33rd bracket, byte 32, without building anything.
  const std::string hostile(60000, '[');
  const RpcError error = rejected(parse_request(hostile));
  EXPECT_EQ(error.code, to_int(ErrorCode::kInvalidRequest));
  EXPECT_EQ(error.data["byte"], 32);
  // Objects count like arrays.
  std::string objects;
  for (int i = 0; i < 40; ++i) objects += "{\"a\":";
  EXPECT_EQ(rejected(parse_request(objects)).code, to_int(ErrorCode::kInvalidRequest));
}

TEST(ParseRequest, ErrorRepliesStayWithinTheLimitsThemselves) {
  // An error echoes the offending value in data.value only while it is small: echoing a 30-deep
  // array would make the reply 33 deep, which the client's own depth check would refuse.
  const RpcError deep = rejected(parse_request(get_with_name(nested_arrays(30))));
  EXPECT_EQ(deep.data["field"], "name");
  EXPECT_FALSE(deep.data.contains("value"));
  const std::string reply = encode_error(deep);
  EXPECT_TRUE(std::holds_alternative<Response>(parse_response(reply.substr(0, reply.size() - 1))))
      << reply;
  const RpcError big =
      rejected(parse_request(get_with_name("[\"" + std::string(3000, 'x') + "\"]")));
  EXPECT_EQ(big.code, to_int(ErrorCode::kInvalidParams));
  EXPECT_FALSE(big.data.contains("value"));
  EXPECT_LT(big.message.size(), 400u);  // the message quotes only an excerpt
  const RpcError digits = rejected(parse_request(get_with_name(std::string(3000, '9'))));
  EXPECT_EQ(digits.code, to_int(ErrorCode::kParseError));
  EXPECT_LT(digits.message.size(), 400u);
  const RpcError small = rejected(parse_request(get_with_name("[[1]]")));
  EXPECT_EQ(small.data["value"], Json::parse("[[1]]"));
}

TEST(ParseRequest, BracketsInsideStringsDoNotCount) {
  const std::string name = std::string(50, '[') + "\\\"" + std::string(50, '{');
  const Request request = accepted(parse_request(get_with_name("\"" + name + "\"")));
  EXPECT_EQ(request.params["name"], std::string(50, '[') + "\"" + std::string(50, '{'));
}

TEST(ParseRequest, RejectsNonFiniteNumbersInEveryForm) {
  for (const std::string token :
       {"NaN", "nan", "-NaN", "Infinity", "-Infinity", "inf", "-inf", "INF"}) {
    const RpcError error = rejected(parse_request(
        R"({"jsonrpc":"2.0","id":1,"method":"advance","params":{"duration":)" + token + "}}"));
    EXPECT_EQ(error.code, to_int(ErrorCode::kParseError)) << token;
    EXPECT_EQ(error.data["value"], token);
    EXPECT_NE(error.message.find("finite"), std::string::npos) << error.message;
  }
  for (const std::string literal : {"1e999", "-1e400", "2e308"}) {
    const RpcError error = rejected(parse_request(
        R"({"jsonrpc":"2.0","id":1,"method":"advance","params":{"duration":)" + literal + "}}"));
    EXPECT_EQ(error.code, to_int(ErrorCode::kParseError)) << literal;
    EXPECT_NE(error.message.find("finite"), std::string::npos) << error.message;
  }
  // The largest finite double is fine.
  accepted(parse_request(
      R"({"jsonrpc":"2.0","id":1,"method":"advance","params":{"duration":1.7976931348623157e308}})"));
}

TEST(ParseRequest, RejectsInvalidUtf8) {
  const std::string line =
      "{\"jsonrpc\":\"2.0\",\"id\":1,\"method\":\"get\",\"params\":{\"name\":\"\xff\xfe\"}}";
  EXPECT_EQ(rejected(parse_request(line)).code, to_int(ErrorCode::kParseError));
}

TEST(ParseRequest, SchemaErrorsNameTheField) {
  struct Case {
    std::string params;
    std::string method;
    std::string field;
    std::string in_message;
  };
  const std::vector<Case> cases = {
      {R"({"duration":"10"})", "advance", "duration", "\"duration\" must be a number"},
      {R"({"duration":10,"wiat":true})", "advance", "wiat", "did you mean \"wait\""},
      {R"({})", "run_until", "time", "missing required param \"time\""},
      {R"({"name":"mu","value":1,"at_step":2.5})", "set", "at_step", "must be an integer"},
      {R"({"what":"columnz"})", "query", "what", "did you mean \"columns\""},
      {R"({"interval":0})", "subscribe", "interval", "must be > 0"},
      {R"({"interval":1,"observables":["Q",7]})", "subscribe", "observables[1]", "must be"},
      {R"({"action":"add","items":[{"name":"mu","value":0.1,"at_time":1},{"name":"mu","at_time":2}]})",
       "schedule", "items[1].value", "missing required member \"value\""},
      {R"({"action":"clear","items":[{"name":"mu","value":1,"at_step":3}]})", "schedule", "items",
       "only allowed when \"action\" is \"add\""},
      {R"({"checkpoint":0})", "shutdown", "checkpoint", "must be a boolean"},
  };
  for (const Case& c : cases) {
    const std::string line =
        R"({"jsonrpc":"2.0","id":"t","method":")" + c.method + R"(","params":)" + c.params + "}";
    const RpcError error = rejected(parse_request(line));
    EXPECT_EQ(error.code, to_int(ErrorCode::kInvalidParams)) << line;
    EXPECT_EQ(error.id, "t");
    EXPECT_EQ(error.data.value("field", ""), c.field) << line;
    EXPECT_NE(error.message.find("invalid params for \"" + c.method + "\""), std::string::npos)
        << error.message;
    EXPECT_NE(error.message.find(c.in_message), std::string::npos) << error.message;
  }
}

TEST(ParseRequest, UnknownParamListsTheAllowedOnes) {
  const RpcError error = rejected(
      parse_request(R"({"jsonrpc":"2.0","id":1,"method":"subscribe","params":{"intervall":1}})"));
  EXPECT_EQ(error.data["field"], "intervall");
  EXPECT_EQ(error.data["allowed"], (Json{"interval", "observables"}));
  EXPECT_NE(error.message.find("allowed params: interval, observables"), std::string::npos)
      << error.message;
  EXPECT_NE(error.message.find("did you mean \"interval\""), std::string::npos) << error.message;
}

TEST(ParseRequest, FillsDefaultsAndNormalizesIntegers) {
  const Request advance = accepted(
      parse_request(R"({"jsonrpc":"2.0","id":1,"method":"advance","params":{"duration":5}})"));
  EXPECT_EQ(advance.params, (Json{{"duration", 5}, {"wait", true}}));

  const Request set = accepted(parse_request(
      R"({"jsonrpc":"2.0","id":1,"method":"set","params":{"name":"mu","value":2.0,"at_step":2.5e2}})"));
  EXPECT_TRUE(set.params["at_step"].is_number_integer());
  EXPECT_EQ(set.params["at_step"].get<std::int64_t>(), 250);
  EXPECT_TRUE(set.params["value"].is_number_float());  // "number" values are left alone

  const Request item = accepted(parse_request(
      R"({"jsonrpc":"2.0","id":1,"method":"schedule","params":{"action":"add","items":[{"name":"mu","value":0.2,"at_step":1e2}]}})"));
  EXPECT_TRUE(item.params["items"][0]["at_step"].is_number_integer());
}

TEST(ParseRequest, ErrorsInNotificationsAreMarkedNotToBeSent) {
  const RpcError unknown = rejected(parse_request(R"({"jsonrpc":"2.0","method":"stauts"})"));
  EXPECT_EQ(unknown.code, to_int(ErrorCode::kMethodNotFound));
  EXPECT_TRUE(unknown.notification);
  const RpcError params =
      rejected(parse_request(R"({"jsonrpc":"2.0","method":"advance","params":{"duration":"x"}})"));
  EXPECT_TRUE(params.notification);
  // An envelope error cannot know whether it was meant as a notification: it is answered.
  const RpcError envelope = rejected(parse_request(R"({"jsonrpc":"1.0","method":"pause"})"));
  EXPECT_FALSE(envelope.notification);
  // With an id, errors are always answered.
  EXPECT_FALSE(
      rejected(parse_request(R"({"jsonrpc":"2.0","id":1,"method":"stauts"})")).notification);
}

TEST(ParseRequest, ErrorForCarriesTheRequestId) {
  const Request request = accepted(parse_request(R"({"jsonrpc":"2.0","id":42,"method":"pause"})"));
  const RpcError error =
      error_for(request, ErrorCode::kSimulationStopped, "stopped", Json{{"field", "x"}});
  EXPECT_EQ(error.id, 42);
  EXPECT_EQ(error.code, -32008);
  EXPECT_FALSE(error.notification);
  const Request note = accepted(parse_request(R"({"jsonrpc":"2.0","method":"pause"})"));
  EXPECT_TRUE(error_for(note, ErrorCode::kSimulationStopped, "stopped").notification);
}

TEST(ParseRequest, UsesTheTableItIsGiven) {
  const SchemaFile files[] = {{SchemaKind::kMethod, "ping", R"({
    "name": "ping", "summary": "s", "description": "d", "mutating": false,
    "params": {"type": "object", "properties": {"n": {"type": "integer", "description": "n"}},
               "additionalProperties": false},
    "result": {"type": "object", "properties": {
                 "step": {"type": "integer", "description": "s"},
                 "time": {"type": "number", "description": "t"}},
               "required": ["step", "time"], "additionalProperties": false},
    "errors": []})"}};
  const MethodTable table = MethodTable::from_files(files);
  EXPECT_EQ(
      accepted(parse_request(R"({"jsonrpc":"2.0","id":1,"method":"ping","params":{"n":3}})", table))
          .params["n"],
      3);
  const RpcError status =
      rejected(parse_request(R"({"jsonrpc":"2.0","id":1,"method":"status"})", table));
  EXPECT_EQ(status.code, to_int(ErrorCode::kMethodNotFound));
  EXPECT_EQ(status.data["allowed"], Json{"ping"});
}

TEST(ParseRequest, NeverThrowsOnGarbageOrMutatedRequests) {
  // Random bytes and random single-byte mutations of valid requests: every outcome is either a
  // request or an error with a code from the catalogue, and never an exception.
  const std::vector<std::string> seeds = {
      R"({"jsonrpc":"2.0","id":1,"method":"schedule","params":{"action":"add","items":[{"name":"mu","value":0.1,"at_time":5}]}})",
      R"({"jsonrpc":"2.0","id":"a","method":"subscribe","params":{"interval":1,"observables":["Q"]}})",
      R"({"jsonrpc":"2.0","id":2,"method":"set","params":{"name":"mu","value":0.3,"at_step":10}})"};
  const std::string alphabet = "{}[]\":,0123456789.eE+-tfnaNIul \\\x80\xff";
  std::mt19937 random(2024);
  for (int trial = 0; trial < 20000; ++trial) {
    std::string line = seeds[static_cast<std::size_t>(trial) % seeds.size()];
    const int mutations = 1 + trial % 4;
    for (int m = 0; m < mutations; ++m) {
      const std::size_t at = std::uniform_int_distribution<std::size_t>(0, line.size() - 1)(random);
      line[at] =
          alphabet[std::uniform_int_distribution<std::size_t>(0, alphabet.size() - 1)(random)];
    }
    ParsedRequest parsed;
    ASSERT_NO_THROW(parsed = parse_request(line)) << line;
    if (const auto* error = std::get_if<RpcError>(&parsed)) {
      ASSERT_NE(find_error(error->code), nullptr) << line;
      ASSERT_FALSE(error->message.empty());
      ASSERT_NO_THROW((void)encode_error(*error));
    }
  }
}

// Issue 14 item 20: 2^63 does not wrap around to -2^63 ("... is in the past"): it is refused as
// invalid params, in a set and inside a schedule's items alike; 2^63 - 1 still parses.
TEST(ParseRequest, IntegersBeyondSixtyFourBitsAreInvalidParams) {
  const RpcError set = rejected(parse_request(
      R"({"jsonrpc":"2.0","id":1,"method":"set","params":{"name":"mu","value":0.2,"at_step":9223372036854775808}})"));
  EXPECT_EQ(set.code, to_int(ErrorCode::kInvalidParams));
  EXPECT_NE(set.message.find("at_step"), std::string::npos) << set.message;
  EXPECT_NE(set.message.find("9223372036854775808"), std::string::npos) << set.message;
  const RpcError item = rejected(parse_request(
      R"({"jsonrpc":"2.0","id":1,"method":"schedule","params":{"action":"add","items":[{"name":"mu","value":0.2,"at_step":18446744073709551615}]}})"));
  EXPECT_EQ(item.code, to_int(ErrorCode::kInvalidParams));
  const Request largest = accepted(parse_request(
      R"({"jsonrpc":"2.0","id":1,"method":"set","params":{"name":"mu","value":0.2,"at_step":9223372036854775807}})"));
  EXPECT_EQ(largest.params.at("at_step").get<std::int64_t>(), 9223372036854775807LL);
}

// Issue 14 item 23: the schema's bounds on `schedule add` and the request line limit agree: the
// most items the schema takes, each as long as it allows, still fit in one line; one more item,
// or a longer name, is refused by the schema (-32602), never by the line cap.
TEST(ParseRequest, TheLargestScheduleAddFitsOneRequestLine) {
  auto schedule_line = [](std::size_t n, std::size_t name_bytes) {
    Json items = Json::array();
    for (std::size_t k = 0; k < n; ++k) {
      items.push_back({{"name", std::string(name_bytes, 'n')},
                       {"value", std::string(kMaxScheduleNameBytes, 'v')},
                       {"at_time", 1.2345678901234567e+300}});
    }
    return Json{{"jsonrpc", "2.0"}, {"id", 9223372036854775807LL}, {"method", "schedule"},
                {"params", {{"action", "add"}, {"items", items}}}}.dump();
  };
  const std::string largest = schedule_line(kMaxScheduleItems, kMaxScheduleNameBytes);
  EXPECT_LE(largest.size(), kMaxLineBytes);
  EXPECT_EQ(accepted(parse_request(largest)).params.at("items").size(), kMaxScheduleItems);
  EXPECT_EQ(rejected(parse_request(schedule_line(kMaxScheduleItems + 1, 1))).code,
            to_int(ErrorCode::kInvalidParams));
  EXPECT_EQ(rejected(parse_request(schedule_line(1, kMaxScheduleNameBytes + 1))).code,
            to_int(ErrorCode::kInvalidParams));
  const Json& items = MethodTable::builtin().find("schedule")->params.at("properties").at("items");
  EXPECT_EQ(items.at("maxItems").get<std::size_t>(), kMaxScheduleItems);
  EXPECT_EQ(items.at("items").at("properties").at("name").at("maxLength").get<std::size_t>(),
            kMaxScheduleNameBytes);
}

}  // namespace
}  // namespace rods::proto
