// PROTOCOL.md and proto/methods/*.json describe the same protocol: neither can drift alone.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "doc_check.hpp"
#include "rods/proto/method_table.hpp"
#include "test_support.hpp"

namespace rods::proto {
namespace {

namespace fs = std::filesystem;
using testing::protocol_doc_problems;

std::string protocol_md() {
  return testing::read_text(testing::proto_dir() / "PROTOCOL.md");
}

std::string joined(const std::vector<std::string>& problems) {
  std::string text;
  for (const std::string& problem : problems) text += problem + "\n";
  return text;
}

// The doctored copy of `text` with the first `from` replaced by `to`; fails the test if `from`
// is missing (the mutation would silently test nothing).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "PROTOCOL.md no longer contains: " << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// True when some problem mentions every one of `words`.
bool reported(const std::vector<std::string>& problems, const std::vector<std::string>& words) {
  for (const std::string& problem : problems) {
    bool all = true;
    for (const std::string& word : words) all = all && problem.find(word) != std::string::npos;
    if (all) return true;
  }
  return false;
}

TEST(ProtocolDoc, AgreesWithTheMethodTable) {
  const auto problems = protocol_doc_problems(protocol_md(), MethodTable::builtin());
  EXPECT_TRUE(problems.empty()) << "PROTOCOL.md and proto/methods/*.json disagree "
                                   "(python3 proto/tools/doc_tables.py prints the tables):\n"
                                << joined(problems);
}

TEST(ProtocolDoc, DetectsAParamMissingFromTheDoc) {
  const std::string doc =
      replaced(protocol_md(),
               "| `duration` | number | yes | How long to run, in simulation time units. |\n", "");
  EXPECT_TRUE(reported(protocol_doc_problems(doc, MethodTable::builtin()),
                       {"`advance` params", "`duration`", "not in the table"}));
}

TEST(ProtocolDoc, DetectsAParamTheSchemaDoesNotHave) {
  const std::string doc =
      replaced(protocol_md(), "| `duration` | number | yes |",
               "| `speed` | number | no | Bogus. |\n| `duration` | number | yes |");
  EXPECT_TRUE(reported(protocol_doc_problems(doc, MethodTable::builtin()),
                       {"`advance` params", "`speed`", "schema does not have"}));
}

TEST(ProtocolDoc, DetectsAWrongTypeOrRequiredness) {
  const std::string base = protocol_md();
  const std::string type =
      replaced(base, "| `duration` | number | yes |", "| `duration` | integer | yes |");
  EXPECT_TRUE(reported(protocol_doc_problems(type, MethodTable::builtin()),
                       {"`duration`", "\"integer\"", "\"number\""}));
  const std::string required =
      replaced(base, "| `duration` | number | yes |", "| `duration` | number | no |");
  EXPECT_TRUE(reported(protocol_doc_problems(required, MethodTable::builtin()),
                       {"`duration`", "Required"}));
}

TEST(ProtocolDoc, DetectsAMissingEnumValueOrDefault) {
  const std::string base = protocol_md();
  const std::string no_enum = replaced(base, "`velocity_profile`, `all`.", "`all`.");
  EXPECT_TRUE(reported(protocol_doc_problems(no_enum, MethodTable::builtin()),
                       {"`query` params", "`what`", "`velocity_profile`"}));
  const std::string no_default =
      replaced(base, "Write a checkpoint before exiting. Default `true`.",
               "Write a checkpoint before exiting.");
  EXPECT_TRUE(reported(protocol_doc_problems(no_default, MethodTable::builtin()),
                       {"`checkpoint`", "default `true`"}));
}

TEST(ProtocolDoc, DetectsAMethodMissingOrUnknown) {
  const std::string doc = replaced(protocol_md(), "### `unsubscribe`", "### `unsubscrib`");
  const auto problems = protocol_doc_problems(doc, MethodTable::builtin());
  EXPECT_TRUE(reported(problems, {"`unsubscribe`", "not documented"}));
  EXPECT_TRUE(reported(problems, {"`unsubscrib`", "no description file"}));
}

TEST(ProtocolDoc, DetectsErrorListDrift) {
  const std::string base = protocol_md();
  const std::string doc =
      replaced(base, "- `-32012` not_available: no observables sample exists yet.", "- nothing");
  EXPECT_TRUE(reported(protocol_doc_problems(doc, MethodTable::builtin()),
                       {"`query` **Errors**", "-32012"}));
  const std::string table =
      replaced(base, "| -32006 | `schedule_conflict` | no |", "| -32006 | `schedule_clash` | no |");
  EXPECT_TRUE(reported(protocol_doc_problems(table, MethodTable::builtin()),
                       {"error row", "schedule_conflict"}));
  const std::string common = replaced(base, "-32009, -32010 and -32011;", "-32009 and -32010;");
  EXPECT_TRUE(reported(protocol_doc_problems(common, MethodTable::builtin()), {"every method"}));
}

TEST(ProtocolDoc, DetectsAnExampleThatTheCodecRefuses) {
  const std::string base = protocol_md();
  const std::string request =
      replaced(base, R"({"jsonrpc":"2.0","id":11,"method":"advance","params":{"duration":10}})",
               R"({"jsonrpc":"2.0","id":11,"method":"advance","params":{"duration":"10"}})");
  EXPECT_TRUE(reported(protocol_doc_problems(request, MethodTable::builtin()),
                       {"`advance` example", "refused"}));
  const std::string result = replaced(base, R"("previous_state":"running","step":120250)",
                                      R"("previous_state":"running","stp":120250)");
  EXPECT_TRUE(reported(protocol_doc_problems(result, MethodTable::builtin()),
                       {"`pause` example", "result"}));
}

TEST(ProtocolDoc, DetectsALimitThatDrifted) {
  const std::string doc = replaced(protocol_md(), "| Request line length | 65536 bytes",
                                   "| Request line length | 4096 bytes");
  EXPECT_TRUE(reported(protocol_doc_problems(doc, MethodTable::builtin()),
                       {"Request line length", "65536"}));
}

TEST(ProtocolDoc, DetectsASchemaChangeTheDocDoesNotFollow) {
  // The other direction: the same document against a table whose advance.json gained a param.
  std::vector<std::string> texts;
  std::vector<std::string> stems;
  std::vector<SchemaKind> kinds;
  for (const auto& [dir, kind] : {std::pair{"methods", SchemaKind::kMethod},
                                  std::pair{"notifications", SchemaKind::kNotification}}) {
    for (const auto& entry : fs::directory_iterator(testing::proto_dir() / dir)) {
      Json document = Json::parse(testing::read_text(entry.path()));
      if (document["name"] == "advance") {
        document["params"]["properties"]["speed"] = {{"type", "number"}, {"description", "new"}};
      }
      texts.push_back(document.dump());
      stems.push_back(entry.path().stem().string());
      kinds.push_back(kind);
    }
  }
  std::vector<SchemaFile> files;
  for (std::size_t i = 0; i < texts.size(); ++i) files.push_back({kinds[i], stems[i], texts[i]});
  const MethodTable table = MethodTable::from_files(files);
  EXPECT_TRUE(reported(protocol_doc_problems(protocol_md(), table),
                       {"`advance` params", "`speed`", "not in the table"}));
}

}  // namespace
}  // namespace rods::proto
