#include "rods/proto/method_table.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <string>

#include "rods/proto/error.hpp"
#include "test_support.hpp"

namespace rods::proto {
namespace {

namespace fs = std::filesystem;
using testing::proto_dir;
using testing::read_text;

TEST(MethodTable, HoldsExactlyTheMethodsOfProtocolVersion1) {
  const std::vector<std::string> expected = {"advance",   "auth",      "checkpoint", "get",
                                             "hello",     "pause",     "query",      "resume",
                                             "run_until", "schedule",  "set",        "shutdown",
                                             "status",    "subscribe", "unsubscribe"};
  EXPECT_EQ(MethodTable::builtin().names(), expected);
  ASSERT_EQ(MethodTable::builtin().notifications().size(), 1u);
  EXPECT_EQ(MethodTable::builtin().notifications()[0].name, "observables");
  EXPECT_EQ(MethodTable::builtin().find("nope"), nullptr);
  EXPECT_EQ(MethodTable::builtin().find("observables"), nullptr);  // not a client method
  EXPECT_NE(MethodTable::builtin().find_notification("observables"), nullptr);
}

TEST(MethodTable, EmbeddedSchemasAreTheFilesOnDisk) {
  // The table is compiled from proto/methods/*.json; a stale build would disagree with them.
  for (const auto& [dir, kind] : {std::pair{"methods", SchemaKind::kMethod},
                                  std::pair{"notifications", SchemaKind::kNotification}}) {
    std::set<std::string> on_disk;
    for (const auto& entry : fs::directory_iterator(proto_dir() / dir)) {
      if (entry.path().extension() == ".json") on_disk.insert(entry.path().stem().string());
    }
    const auto& specs = kind == SchemaKind::kMethod ? MethodTable::builtin().methods()
                                                    : MethodTable::builtin().notifications();
    std::set<std::string> embedded;
    for (const MethodSpec& spec : specs) {
      embedded.insert(spec.name);
      const Json file = Json::parse(read_text(proto_dir() / dir / (spec.name + ".json")));
      EXPECT_EQ(spec.document, file) << spec.name << ": rebuild (the build embeds stale files)";
    }
    EXPECT_EQ(embedded, on_disk) << dir;
  }
}

TEST(MethodTable, EveryResultCarriesStepAndTime) {
  for (const MethodSpec& spec : MethodTable::builtin().methods()) {
    const Json required = spec.result["required"];
    EXPECT_NE(std::find(required.begin(), required.end(), "step"), required.end()) << spec.name;
    EXPECT_NE(std::find(required.begin(), required.end(), "time"), required.end()) << spec.name;
    EXPECT_EQ(spec.params["additionalProperties"], false) << spec.name;
    EXPECT_EQ(spec.result["additionalProperties"], false) << spec.name;
  }
}

TEST(MethodTable, MutatingMethodsAreTheOnesThatChangeTheSimulation) {
  std::set<std::string> mutating;
  for (const MethodSpec& spec : MethodTable::builtin().methods()) {
    if (spec.mutating) mutating.insert(spec.name);
  }
  EXPECT_EQ(mutating, (std::set<std::string>{"advance", "pause", "resume", "run_until", "schedule",
                                             "set", "shutdown"}));
}

TEST(MethodTable, CheckResultValidatesHandlerOutput) {
  const MethodSpec* pause = MethodTable::builtin().find("pause");
  ASSERT_NE(pause, nullptr);
  const Json good = {
      {"state", "paused"}, {"previous_state", "running"}, {"step", 5}, {"time", 0.001}};
  EXPECT_EQ(pause->check_result(good), std::nullopt);
  Json no_time = good;
  no_time.erase("time");
  ASSERT_TRUE(pause->check_result(no_time).has_value());
  EXPECT_EQ(pause->check_result(no_time)->field, "time");
  Json wrong_state = good;
  wrong_state["state"] = "running";
  EXPECT_EQ(pause->check_result(wrong_state)->field, "state");
  Json extra = good;
  extra["surprise"] = 1;
  EXPECT_EQ(pause->check_result(extra)->field, "surprise");
}

TEST(ErrorCatalogue, CodesAndNamesAreUniqueAndInTheirRanges) {
  std::set<int> codes;
  std::set<std::string_view> names;
  for (const ErrorInfo& info : error_catalogue()) {
    const int code = to_int(info.code);
    EXPECT_TRUE(codes.insert(code).second) << code;
    EXPECT_TRUE(names.insert(info.name).second) << info.name;
    const bool standard = code == -32700 || (code <= -32600 && code >= -32603);
    const bool application = code >= kApplicationErrorFirst && code <= kApplicationErrorLast;
    EXPECT_TRUE(standard || application) << code;
    EXPECT_EQ(find_error(code), &info);
    EXPECT_FALSE(info.meaning.empty());
  }
  EXPECT_EQ(find_error(-31000), nullptr);
  for (int code : common_error_codes()) EXPECT_NE(find_error(code), nullptr) << code;
}

TEST(ErrorCatalogue, MethodsOnlyListCodesTheCatalogueKnows) {
  for (const MethodSpec& spec : MethodTable::builtin().methods()) {
    for (int code : spec.errors) EXPECT_NE(find_error(code), nullptr) << spec.name << " " << code;
  }
}

}  // namespace
}  // namespace rods::proto
