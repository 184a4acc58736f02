#include "rods/proto/schema.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <string>

#include "rods/proto/method_table.hpp"

namespace rods::proto {
namespace {

// Validates a copy; returns the violation's field, or "ok".
std::string field_of(const Json& schema, Json value) {
  const auto violation = validate(schema, value);
  return violation ? violation->field : "ok";
}

std::string message_of(const Json& schema, Json value) {
  const auto violation = validate(schema, value);
  return violation ? violation->message : "ok";
}

Json object_schema(Json properties, Json extra = Json::object()) {
  Json schema = {
      {"type", "object"}, {"properties", std::move(properties)}, {"additionalProperties", false}};
  schema.update(extra);
  return schema;
}

const Json kNumber = {{"type", "number"}, {"description", "x"}};

TEST(Schema, TypeListsAndNull) {
  const Json schema = {{"type", {"number", "null"}}};
  EXPECT_EQ(field_of(schema, 1.5), "ok");
  EXPECT_EQ(field_of(schema, nullptr), "ok");
  EXPECT_EQ(field_of(schema, 3), "ok");  // an integer is a number
  EXPECT_EQ(field_of(schema, "1.5"), "");
  EXPECT_NE(message_of(schema, "1.5").find("must be a number or null; got a string \"1.5\""),
            std::string::npos)
      << message_of(schema, "1.5");
}

TEST(Schema, IntegerAcceptsIntegralDoublesAndNormalizesThem) {
  const Json schema = {{"type", "integer"}};
  Json value = 12.0;
  EXPECT_FALSE(validate(schema, value).has_value());
  EXPECT_TRUE(value.is_number_integer());
  EXPECT_EQ(value.get<std::int64_t>(), 12);
  EXPECT_EQ(field_of(schema, 12.5), "");
  EXPECT_EQ(field_of(schema, 1e300), "");  // integral, but beyond int64
  EXPECT_EQ(field_of(schema, std::uint64_t{18446744073709551615u}), "");  // beyond int64 too
  EXPECT_EQ(field_of(schema, true), "");
  // A number-or-integer schema leaves doubles alone.
  Json number = 12.0;
  EXPECT_FALSE(validate(Json{{"type", {"number", "integer"}}}, number).has_value());
  EXPECT_TRUE(number.is_number_float());
}

TEST(Schema, EnumsWithSuggestions) {
  const Json schema = {{"type", "string"}, {"enum", {"add", "list", "clear"}}};
  EXPECT_EQ(field_of(schema, "list"), "ok");
  const auto violation = [&] {
    Json v = "lsit";
    return validate(schema, v);
  }();
  ASSERT_TRUE(violation.has_value());
  EXPECT_EQ(violation->allowed, (Json{"add", "list", "clear"}));
  EXPECT_NE(violation->message.find("did you mean \"list\""), std::string::npos);
  EXPECT_EQ(message_of(schema, "zzzzzz").find("did you mean"), std::string::npos);
}

TEST(Schema, InclusiveAndExclusiveBounds) {
  const Json inclusive = {{"type", "number"}, {"minimum", 0}, {"maximum", 1}};
  EXPECT_EQ(field_of(inclusive, 0), "ok");
  EXPECT_EQ(field_of(inclusive, 1), "ok");
  EXPECT_EQ(field_of(inclusive, -1e-12), "");
  EXPECT_EQ(field_of(inclusive, 1.0000001), "");
  EXPECT_NE(message_of(inclusive, 2).find("must be >= 0 and <= 1; got 2"), std::string::npos);
  const Json exclusive = {{"type", "number"}, {"exclusiveMinimum", 0}, {"exclusiveMaximum", 1}};
  EXPECT_EQ(field_of(exclusive, 0), "");
  EXPECT_EQ(field_of(exclusive, 1), "");
  EXPECT_EQ(field_of(exclusive, 0.5), "ok");
  Json value = -3;
  const auto violation = validate(exclusive, value);
  ASSERT_TRUE(violation.has_value());
  EXPECT_EQ(violation->allowed,
            (Json{{"type", "number"}, {"exclusiveMinimum", 0}, {"exclusiveMaximum", 1}}));
  EXPECT_EQ(violation->value, -3);
}

TEST(Schema, StringAndArrayBounds) {
  const Json text = {{"type", "string"}, {"minLength", 2}, {"maxLength", 3}};
  EXPECT_EQ(field_of(text, "a"), "");
  EXPECT_EQ(field_of(text, "abc"), "ok");
  EXPECT_EQ(field_of(text, "abcd"), "");
  const Json list = {{"type", "array"},
                     {"minItems", 1},
                     {"maxItems", 2},
                     {"uniqueItems", true},
                     {"items", {{"type", "integer"}}}};
  EXPECT_EQ(field_of(list, Json::array()), "");
  EXPECT_EQ(field_of(list, {1, 2}), "ok");
  EXPECT_EQ(field_of(list, {1, 2, 3}), "");
  EXPECT_EQ(field_of(list, {4, 4}), "[1]");
  EXPECT_EQ(field_of(list, {4, "x"}), "[1]");
}

TEST(Schema, NestedPathsNameTheExactElement) {
  const Json item = object_schema({{"at", kNumber}}, {{"required", {"at"}}});
  const Json schema =
      object_schema({{"items", {{"type", "array"}, {"items", item}, {"description", "x"}}}});
  EXPECT_EQ(field_of(schema, Json::parse(R"({"items":[{"at":1},{"at":"no"}]})")), "items[1].at");
  EXPECT_EQ(field_of(schema, Json::parse(R"({"items":[{"at":1},{}]})")), "items[1].at");
  const Json unknown = Json::parse(R"({"items":[{"at":1,"bt":2}]})");
  EXPECT_EQ(field_of(schema, unknown), "items[0].bt");
  EXPECT_NE(message_of(schema, unknown)
                .find("unknown member \"bt\" in \"items[0]\"; allowed members: at"),
            std::string::npos)
      << message_of(schema, unknown);
}

TEST(Schema, AdditionalPropertiesAsASchemaChecksMapValues) {
  const Json schema = {{"type", "object"},
                       {"properties", Json::object()},
                       {"additionalProperties", {{"type", "integer"}}}};
  EXPECT_EQ(field_of(schema, {{"a", 1}, {"b", 2}}), "ok");
  EXPECT_EQ(field_of(schema, {{"a", 1}, {"b", "two"}}), "b");
}

TEST(Schema, UnknownMembersAreReportedBeforeMissingOnes) {
  const Json schema = object_schema({{"value", kNumber}}, {{"required", {"value"}}});
  EXPECT_EQ(field_of(schema, {{"valeu", 1}}), "valeu");
  EXPECT_NE(message_of(schema, {{"valeu", 1}}).find("did you mean \"value\""), std::string::npos);
  EXPECT_EQ(field_of(schema, Json::object()), "value");
}

TEST(Schema, GroupsOfMutuallyExclusiveMembers) {
  const Json at_most = object_schema({{"a", kNumber}, {"b", kNumber}},
                                     Json::parse(R"({"atMostOneOf": [["a", "b"]]})"));
  EXPECT_EQ(field_of(at_most, Json::object()), "ok");
  EXPECT_EQ(field_of(at_most, {{"a", 1}}), "ok");
  EXPECT_EQ(field_of(at_most, {{"a", 1}, {"b", 2}}), "b");
  const Json exactly = object_schema({{"a", kNumber}, {"b", kNumber}},
                                     Json::parse(R"({"exactlyOneOf": [["a", "b"]]})"));
  EXPECT_EQ(field_of(exactly, Json::object()), "a");
  EXPECT_EQ(field_of(exactly, {{"b", 1}}), "ok");
  EXPECT_EQ(field_of(exactly, {{"a", 1}, {"b", 2}}), "b");
}

TEST(Schema, PresentWhenRequiresAndForbids) {
  const Json schema =
      object_schema({{"mode", {{"type", "string"}, {"description", "m"}}},
                     {"extra", {{"type", "integer"}, {"description", "e"}}}},
                    Json::parse(R"({"presentWhen": {"extra": {"mode": ["on", "both"]}}})"));
  EXPECT_EQ(field_of(schema, {{"mode", "on"}, {"extra", 1}}), "ok");
  EXPECT_EQ(field_of(schema, {{"mode", "both"}}), "extra");
  EXPECT_EQ(field_of(schema, {{"mode", "off"}}), "ok");
  EXPECT_EQ(field_of(schema, {{"mode", "off"}, {"extra", 1}}), "extra");
  EXPECT_NE(message_of(schema, {{"mode", "off"}, {"extra", 1}}).find("only allowed when"),
            std::string::npos);
}

TEST(Schema, ApplyDefaultsFillsOnlyWhatIsMissing) {
  const Json schema =
      object_schema({{"wait", {{"type", "boolean"}, {"default", true}, {"description", "w"}}},
                     {"what", {{"type", "string"}, {"default", "all"}, {"description", "w"}}},
                     {"n", kNumber}});
  Json params = {{"what", "stress"}};
  apply_defaults(schema, params);
  EXPECT_EQ(params, (Json{{"wait", true}, {"what", "stress"}}));
}

TEST(Schema, DescribeTypeMatchesTheDocumentation) {
  EXPECT_EQ(describe_type(Json{{"type", "integer"}}), "integer");
  EXPECT_EQ(describe_type(Json{{"type", {"number", "null"}}}), "number or null");
  EXPECT_EQ(describe_type(Json{{"type", "array"}, {"items", {{"type", "string"}}}}),
            "array of string");
  EXPECT_EQ(describe_type(Json{{"type", "array"}}), "array");
  EXPECT_EQ(describe_type(Json::object()), "any");
}

TEST(CheckSchema, AcceptsTheDialect) {
  const Json schema =
      object_schema({{"a", {{"type", "integer"}, {"minimum", 0}, {"description", "a"}}},
                     {"b",
                      {{"type", "array"},
                       {"items", {{"type", "string"}}},
                       {"minItems", 1},
                       {"description", "b"}}}},
                    Json::parse(R"({"required": ["a"], "atMostOneOf": [["a", "b"]]})"));
  EXPECT_EQ(check_schema(schema), std::nullopt);
}

TEST(CheckSchema, CatchesMistakesInSchemaFiles) {
  const auto problem = [](Json schema) { return check_schema(schema, "params").value_or("ok"); };
  EXPECT_NE(problem({{"type", "number"}, {"maximun", 1}}).find("did you mean \"maximum\""),
            std::string::npos);
  EXPECT_NE(problem({{"type", "float"}}).find("unknown type"), std::string::npos);
  EXPECT_NE(problem(object_schema({{"a", kNumber}}, {{"required", {"b"}}})).find("\"b\""),
            std::string::npos);
  EXPECT_NE(problem(object_schema({{"a", {{"type", "number"}}}})).find("description"),
            std::string::npos);
  EXPECT_NE(
      problem(object_schema({{"a", {{"type", "number"}, {"default", "x"}, {"description", "a"}}}}))
          .find("default"),
      std::string::npos);
  EXPECT_NE(
      problem(object_schema({{"a", kNumber}}, Json::parse(R"({"atMostOneOf": [["a", "c"]]})"))),
      "ok");
  EXPECT_NE(problem(object_schema({{"a", kNumber}},
                                  Json::parse(R"({"presentWhen": {"z": {"a": [1]}}})"))),
            "ok");
  EXPECT_NE(problem({{"type", "string"}, {"minLength", -1}}), "ok");
  EXPECT_NE(problem(object_schema(
                {{"a", {{"type", "array"}, {"items", {{"typo", 1}}}, {"description", "a"}}}})),
            "ok");
}

// ---- MethodTable::from_files refuses malformed description files ----------------------------

std::string method_file(const std::string& name, const std::string& params_properties,
                        const std::string& result_required, const std::string& errors = "[]") {
  return R"({"name": ")" + name +
         R"(", "summary": "s", "description": "d", "mutating": false,
      "params": {"type": "object", "properties": {)" +
         params_properties + R"(}, "additionalProperties": false},
      "result": {"type": "object", "properties": {
        "step": {"type": "integer", "description": "s"},
        "time": {"type": "number", "description": "t"}},
        "required": )" +
         result_required + R"(, "additionalProperties": false},
      "errors": )" +
         errors + "}";
}

std::string load_problem(SchemaKind kind, std::string_view stem, const std::string& text) {
  const SchemaFile files[] = {{kind, stem, text}};
  try {
    (void)MethodTable::from_files(files);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "ok";
}

TEST(MethodTableFiles, AcceptsAWellFormedFile) {
  EXPECT_EQ(
      load_problem(SchemaKind::kMethod, "ping", method_file("ping", "", R"(["step","time"])")),
      "ok");
}

TEST(MethodTableFiles, RefusesMalformedFiles) {
  const auto refused = [](std::string_view stem, const std::string& text,
                          const std::string& expected) {
    const std::string problem = load_problem(SchemaKind::kMethod, stem, text);
    EXPECT_NE(problem.find(expected), std::string::npos) << problem;
    EXPECT_NE(problem.find("proto/methods/" + std::string(stem) + ".json"), std::string::npos)
        << problem;
  };
  refused("ping", "{not json", "not valid JSON");
  refused("pong", method_file("ping", "", R"(["step","time"])"), "file name");
  refused("ping", method_file("ping", "", R"(["step"])"), "\"time\"");
  refused("ping", method_file("ping", "", R"(["step","time"])", "[-32602]"), "every method");
  refused("ping", method_file("ping", "", R"(["step","time"])", "[-31999]"), "catalogue");
  refused("ping", method_file("ping", R"("n": {"type": "number"})", R"(["step","time"])"),
          "description");
  std::string open = method_file("ping", "", R"(["step","time"])");
  open.replace(open.find("\"additionalProperties\": false"), 29, "\"additionalProperties\": true");
  refused("ping", open, "additionalProperties");
  std::string extra = method_file("ping", "", R"(["step","time"])");
  extra.insert(1, R"("mutatng": true, )");
  refused("ping", extra, "did you mean \"mutating\"");
}

}  // namespace
}  // namespace rods::proto
