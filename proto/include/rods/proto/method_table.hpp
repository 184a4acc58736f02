// MethodTable: every protocol method and notification with its schemas, generated at build time
// from proto/methods/*.json and proto/notifications/*.json (the only place they are described).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rods/proto/json.hpp"
#include "rods/proto/schema.hpp"

namespace rods::proto {

enum class SchemaKind {
  kMethod,        // client -> server request; proto/methods/<name>.json
  kNotification,  // server -> client notification; proto/notifications/<name>.json
};

/// One description file: its kind, file stem (must equal its "name") and text.
struct SchemaFile {
  SchemaKind kind;
  std::string_view stem;
  std::string_view text;
};

/// One method (or notification) as its JSON file describes it.
struct MethodSpec {
  SchemaKind kind = SchemaKind::kMethod;
  std::string name;
  std::string summary;      // one line
  std::string description;  // a paragraph
  bool mutating = false;    // changes the simulation: goes through the command queue and journal
  Json params;              // schema of params (always type object, additionalProperties false)
  Json result;              // schema of the result object; null for a notification
  std::vector<int> errors;  // codes this method may return beyond those every method may return
  Json document;            // the whole file, parsed

  /// Checks a result object produced by a handler against the result schema (server tests use
  /// it on every reply). Returns the first violation, or nullopt.
  std::optional<SchemaViolation> check_result(const Json& result) const;
};

class MethodTable {
 public:
  /// The table built into this library from proto/*/*.json. Parsed and checked on first use;
  /// throws std::logic_error naming the file if one of them is malformed (the proto tests fail
  /// first, so a released binary never does).
  static const MethodTable& builtin();

  /// Builds a table from description files; throws std::invalid_argument naming the file and
  /// the problem when one is malformed.
  static MethodTable from_files(std::span<const SchemaFile> files);

  /// The client-to-server method called `name`, or nullptr.
  const MethodSpec* find(std::string_view name) const;
  /// The server-to-client notification called `name`, or nullptr.
  const MethodSpec* find_notification(std::string_view name) const;

  /// All methods, sorted by name. The server's dispatch table must have a handler for each.
  const std::vector<MethodSpec>& methods() const { return methods_; }
  /// All notifications, sorted by name.
  const std::vector<MethodSpec>& notifications() const { return notifications_; }
  /// Method names, sorted.
  std::vector<std::string> names() const;

 private:
  std::vector<MethodSpec> methods_;
  std::vector<MethodSpec> notifications_;
};

/// The codes every method may return, so method files need not repeat them: -32700, -32600,
/// -32601, -32602, -32603, -32000, -32001, -32009, -32010, -32011.
std::span<const int> common_error_codes();

}  // namespace rods::proto
