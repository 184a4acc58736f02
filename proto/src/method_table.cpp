#include "rods/proto/method_table.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

#include "embedded_schemas.hpp"
#include "rods/proto/error.hpp"
#include "rods/proto/suggest.hpp"

namespace rods::proto {
namespace {

constexpr std::array kCommonErrorCodes = {
    to_int(ErrorCode::kParseError),     to_int(ErrorCode::kInvalidRequest),
    to_int(ErrorCode::kMethodNotFound), to_int(ErrorCode::kInvalidParams),
    to_int(ErrorCode::kInternalError),  to_int(ErrorCode::kShuttingDown),
    to_int(ErrorCode::kUnauthorized),   to_int(ErrorCode::kLineTooLong),
    to_int(ErrorCode::kTooManyClients), to_int(ErrorCode::kIdleTimeout),
};

std::string file_name(const SchemaFile& file) {
  return std::string(file.kind == SchemaKind::kMethod ? "methods/" : "notifications/") +
         std::string(file.stem) + ".json";
}

[[noreturn]] void fail(const SchemaFile& file, const std::string& problem) {
  throw std::invalid_argument("proto/" + file_name(file) + ": " + problem);
}

const Json& member(const SchemaFile& file, const Json& document, const char* name,
                   Json::value_t type) {
  const auto it = document.find(name);
  if (it == document.end()) fail(file, std::string("missing member \"") + name + "\"");
  if (it->type() != type) {
    fail(file, std::string("member \"") + name + "\" has the wrong type");
  }
  return *it;
}

// Every result and every notification says when it was produced (PROTOCOL.md, "Step and time").
void require_step_and_time(const SchemaFile& file, const Json& schema, const char* where) {
  const Json required = schema.value("required", Json::array());
  for (const char* name : {"step", "time"}) {
    const bool listed = std::find(required.begin(), required.end(), name) != required.end();
    if (!listed) fail(file, std::string(where) + " must require \"" + name + "\"");
  }
  if (schema["properties"]["step"].value("type", Json()) != "integer" ||
      schema["properties"]["time"].value("type", Json()) != "number") {
    fail(file, std::string(where) + ": \"step\" must be an integer and \"time\" a number");
  }
}

void require_closed_object(const SchemaFile& file, const Json& schema, const char* where) {
  if (schema.value("type", Json()) != "object" || !schema.contains("properties") ||
      schema.value("additionalProperties", Json(true)) != false) {
    fail(file, std::string(where) +
                   " must be {\"type\": \"object\", \"properties\": {...}, "
                   "\"additionalProperties\": false}");
  }
}

MethodSpec parse_file(const SchemaFile& file) {
  Json document;
  try {
    document = Json::parse(file.text);
  } catch (const Json::exception& error) {
    fail(file, std::string("not valid JSON: ") + error.what());
  }
  if (!document.is_object()) fail(file, "must hold a JSON object");

  const bool is_method = file.kind == SchemaKind::kMethod;
  std::vector<std::string> allowed = {"name", "summary", "description", "params"};
  if (is_method) allowed.insert(allowed.end(), {"mutating", "result", "errors"});
  for (const auto& [key, unused] : document.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      fail(file, "unknown member \"" + key + "\"; allowed: " + detail::join(allowed) +
                     detail::did_you_mean(key, allowed));
    }
  }

  MethodSpec spec;
  spec.kind = file.kind;
  spec.name = member(file, document, "name", Json::value_t::string).get<std::string>();
  if (spec.name != file.stem) fail(file, "\"name\" must equal the file name");
  spec.summary = member(file, document, "summary", Json::value_t::string).get<std::string>();
  spec.description =
      member(file, document, "description", Json::value_t::string).get<std::string>();
  spec.params = member(file, document, "params", Json::value_t::object);
  if (auto problem = check_schema(spec.params, "params")) fail(file, *problem);
  require_closed_object(file, spec.params, "params");

  if (is_method) {
    spec.mutating = member(file, document, "mutating", Json::value_t::boolean).get<bool>();
    spec.result = member(file, document, "result", Json::value_t::object);
    if (auto problem = check_schema(spec.result, "result")) fail(file, *problem);
    require_closed_object(file, spec.result, "result");
    require_step_and_time(file, spec.result, "result");
    for (const Json& code : member(file, document, "errors", Json::value_t::array)) {
      if (!code.is_number_integer() || find_error(code.get<int>()) == nullptr) {
        fail(file, "\"errors\" lists " + dump_compact(code) + ", which is not in the catalogue");
      }
      const auto common = common_error_codes();
      if (std::find(common.begin(), common.end(), code.get<int>()) != common.end()) {
        fail(file, "\"errors\" lists " + dump_compact(code) +
                       ", which every method may return; list only the method's own codes");
      }
      spec.errors.push_back(code.get<int>());
    }
  } else {
    require_step_and_time(file, spec.params, "params");
  }
  spec.document = std::move(document);
  return spec;
}

}  // namespace

std::span<const int> common_error_codes() {
  return kCommonErrorCodes;
}

std::optional<SchemaViolation> MethodSpec::check_result(const Json& value) const {
  Json copy = value;
  return validate(result, copy);
}

MethodTable MethodTable::from_files(std::span<const SchemaFile> files) {
  MethodTable table;
  for (const SchemaFile& file : files) {
    MethodSpec spec = parse_file(file);
    auto& list = file.kind == SchemaKind::kMethod ? table.methods_ : table.notifications_;
    for (const MethodSpec& existing : list) {
      if (existing.name == spec.name) fail(file, "a second description of \"" + spec.name + "\"");
    }
    list.push_back(std::move(spec));
  }
  const auto by_name = [](const MethodSpec& a, const MethodSpec& b) { return a.name < b.name; };
  std::sort(table.methods_.begin(), table.methods_.end(), by_name);
  std::sort(table.notifications_.begin(), table.notifications_.end(), by_name);
  return table;
}

const MethodTable& MethodTable::builtin() {
  static const MethodTable kTable = [] {
    try {
      return from_files(detail::embedded_schema_files());
    } catch (const std::invalid_argument& error) {
      throw std::logic_error(std::string("the built-in protocol description is broken: ") +
                             error.what());
    }
  }();
  return kTable;
}

const MethodSpec* MethodTable::find(std::string_view name) const {
  for (const MethodSpec& spec : methods_) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

const MethodSpec* MethodTable::find_notification(std::string_view name) const {
  for (const MethodSpec& spec : notifications_) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

std::vector<std::string> MethodTable::names() const {
  std::vector<std::string> names;
  for (const MethodSpec& spec : methods_) names.push_back(spec.name);
  return names;
}

}  // namespace rods::proto
