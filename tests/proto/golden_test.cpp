// Replays every case of proto/golden/*.jsonl through the codec (see proto/golden/README.md).

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "rods/proto/encode.hpp"
#include "rods/proto/request.hpp"
#include "rods/proto/response.hpp"
#include "test_support.hpp"

namespace rods::proto {
namespace {

namespace fs = std::filesystem;

struct GoldenCase {
  std::string file;  // stem, e.g. "params"
  int line = 0;      // 1-based line in the file
  Json spec;         // {"case", "send", "expect"}

  std::string where() const {
    return "proto/golden/" + file + ".jsonl:" + std::to_string(line) + " (" +
           spec.value("case", "?") + ")";
  }
};

// gtest prints parameters in failure messages and test lists; show where the case is.
void PrintTo(const GoldenCase& golden, std::ostream* out) {
  *out << golden.where();
}

const std::vector<std::string> kGoldenFiles = {"envelope", "limits", "params", "methods"};

std::vector<GoldenCase> load_cases() {
  std::vector<GoldenCase> cases;
  for (const std::string& file : kGoldenFiles) {
    const fs::path path = testing::proto_dir() / "golden" / (file + ".jsonl");
    if (!fs::exists(path)) continue;  // GoldenFiles.AllPresent reports it
    int number = 0;
    for (const std::string& text : testing::split_lines(testing::read_text(path))) {
      ++number;
      if (text.empty()) continue;
      cases.push_back({file, number, Json::parse(text)});
    }
  }
  return cases;
}

const std::vector<GoldenCase>& all_cases() {
  static const std::vector<GoldenCase> kCases = load_cases();
  return kCases;
}

std::string line_to_send(const Json& send) {
  return send.is_string() ? send.get<std::string>() : dump_compact(send);
}

// Every member of `expected` is in `actual` with an equal value (recursively for objects).
bool contains_subset(const Json& expected, const Json& actual) {
  if (!expected.is_object()) return expected == actual;
  if (!actual.is_object()) return false;
  for (const auto& [key, value] : expected.items()) {
    if (!actual.contains(key) || !contains_subset(value, actual[key])) return false;
  }
  return true;
}

class Golden : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(Golden, CodecGivesTheExpectedOutcome) {
  const GoldenCase& golden = GetParam();
  SCOPED_TRACE(golden.where());
  ASSERT_TRUE(golden.spec.contains("send") && golden.spec.contains("expect"));
  const Json& expect = golden.spec["expect"];
  const std::string line = line_to_send(golden.spec["send"]);
  const ParsedRequest parsed = parse_request(line);
  const std::string outcome = expect.value("codec", "");

  if (outcome == "accepted") {
    if (const auto* error = std::get_if<RpcError>(&parsed)) {
      FAIL() << "rejected: " << encode_error(*error);
    }
    const Request& request = std::get<Request>(parsed);
    EXPECT_EQ(request.method, expect.at("method"));
    EXPECT_EQ(request.params, expect.at("params")) << "actual params: " << request.params;
    if (expect.value("notification", false)) {
      EXPECT_TRUE(request.is_notification());
    } else {
      ASSERT_TRUE(request.id.has_value()) << "parsed as a notification";
      EXPECT_EQ(*request.id, expect.at("id"));
    }
    // Re-encoding the parsed request gives the same request back.
    const std::string again = encode_request(request.reply_id(), request.method, request.params);
    const ParsedRequest reparsed =
        parse_request(std::string_view(again).substr(0, again.size() - 1));
    ASSERT_TRUE(std::holds_alternative<Request>(reparsed));
    EXPECT_EQ(std::get<Request>(reparsed).params, request.params);
    return;
  }

  ASSERT_EQ(outcome, "rejected") << "expect.codec must be \"accepted\" or \"rejected\"";
  if (const auto* request = std::get_if<Request>(&parsed)) {
    FAIL() << "accepted as " << request->method << " " << request->params;
  }
  const RpcError& error = std::get<RpcError>(parsed);
  const std::string reply = encode_error(error);
  SCOPED_TRACE("actual reply: " + reply);
  EXPECT_EQ(error.code, expect.at("error").at("code").get<int>());
  EXPECT_EQ(error.id, expect.at("id"));
  EXPECT_EQ(error.notification, !expect.value("reply", true));
  if (expect["error"].contains("data")) {
    EXPECT_TRUE(contains_subset(expect["error"]["data"], error.data));
  }
  for (const Json& part : expect.value("message_contains", Json::array())) {
    EXPECT_NE(error.message.find(part.get<std::string>()), std::string::npos)
        << "message lacks \"" << part.get<std::string>() << "\"";
  }
  // The reply a server would send reads back as the same error.
  const ServerMessage read_back =
      parse_response(std::string_view(reply).substr(0, reply.size() - 1));
  ASSERT_TRUE(std::holds_alternative<Response>(read_back));
  const Response& response = std::get<Response>(read_back);
  ASSERT_TRUE(response.error.has_value());
  EXPECT_EQ(response.error->code, error.code);
  EXPECT_EQ(response.error->message, error.message);
  EXPECT_EQ(response.id, error.id);
}

std::string case_name(const ::testing::TestParamInfo<GoldenCase>& info) {
  return info.param.file + "_line" + std::to_string(info.param.line);
}

INSTANTIATE_TEST_SUITE_P(Transcripts, Golden, ::testing::ValuesIn(all_cases()), case_name);

TEST(GoldenFiles, AllPresentAndNonEmpty) {
  for (const std::string& file : kGoldenFiles) {
    const fs::path path = testing::proto_dir() / "golden" / (file + ".jsonl");
    ASSERT_TRUE(fs::exists(path)) << path;
    EXPECT_FALSE(testing::split_lines(testing::read_text(path)).empty()) << path;
  }
  // No other transcript files that this test would silently skip.
  for (const auto& entry : fs::directory_iterator(testing::proto_dir() / "golden")) {
    if (entry.path().extension() != ".jsonl") continue;
    const std::string stem = entry.path().stem().string();
    EXPECT_NE(std::find(kGoldenFiles.begin(), kGoldenFiles.end(), stem), kGoldenFiles.end())
        << entry.path() << " is not replayed: add it to kGoldenFiles";
  }
}

TEST(GoldenFiles, EveryMethodHasAnAcceptedRequest) {
  std::set<std::string> covered;
  for (const GoldenCase& golden : all_cases()) {
    if (golden.spec["expect"].value("codec", "") == "accepted") {
      covered.insert(golden.spec["expect"]["method"].get<std::string>());
    }
  }
  for (const std::string& name : MethodTable::builtin().names()) {
    EXPECT_TRUE(covered.count(name)) << "no accepted golden request for " << name;
  }
}

TEST(GoldenFiles, EveryCaseHasAUniqueDescription) {
  std::set<std::string> seen;
  for (const GoldenCase& golden : all_cases()) {
    const std::string name = golden.spec.value("case", "");
    EXPECT_FALSE(name.empty()) << golden.where();
    EXPECT_TRUE(seen.insert(name).second) << golden.where() << " repeats a case name";
  }
}

TEST(GoldenComparison, SubsetMatchCanFail) {
  // The matcher the transcripts rely on must be able to say no.
  EXPECT_TRUE(contains_subset(Json{{"field", "a"}}, Json{{"field", "a"}, {"value", 1}}));
  EXPECT_FALSE(contains_subset(Json{{"field", "a"}}, Json{{"field", "b"}}));
  EXPECT_FALSE(contains_subset(Json{{"limit", 32}}, Json::object()));
  EXPECT_FALSE(contains_subset(Json{{"allowed", {"x"}}}, Json{{"allowed", {"x", "y"}}}));
}

}  // namespace
}  // namespace rods::proto
