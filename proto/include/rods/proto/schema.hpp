// The schema dialect of proto/methods/*.json: validation of params and results against it.
//
// A small, strict subset of JSON Schema (draft 2020-12 keywords) plus three rods extensions for
// the rules JSON Schema states only clumsily. PROTOCOL.md, "Schema dialect", is the reference:
//   type (a name or a list of names: object array string number integer boolean null),
//   enum, minimum, maximum, exclusiveMinimum, exclusiveMaximum, minLength, maxLength (bytes),
//   items, minItems, maxItems, uniqueItems, properties, required, additionalProperties (false,
//   true or a schema), default, and the annotations description, unit, title, examples;
//   extensions: atMostOneOf / exactlyOneOf (lists of property-name groups) and presentWhen
//   ({"items": {"action": ["add"]}}: items is required when action is "add", forbidden else).
#pragma once

#include <optional>
#include <string>

#include "rods/proto/json.hpp"

namespace rods::proto {

/// The first way a value fails its schema.
struct SchemaViolation {
  /// Where, relative to the validated value: "duration", "items[2].at_time"; "" is the value
  /// itself. This is what error.data.field carries.
  std::string field;
  /// A complete sentence for humans naming the field, what was wrong and what to send instead,
  /// e.g. `"duration" must be a number > 0; got -5`.
  std::string message;
  /// The offending value; discarded (Json::value_t::discarded) when the field is missing.
  Json value = Json(Json::value_t::discarded);
  /// What would have been accepted: an array of names or values (unknown member, enum), or an
  /// object holding the violated constraint ({"type": "number", "exclusiveMinimum": 0}); null
  /// when nothing short fits.
  Json allowed;
};

/// Checks `value` against `schema`. As a side effect it normalizes `value` where the schema says
/// "integer" and the value is a double with no fractional part (10.0 -> 10), so that consumers can
/// rely on Json::is_number_integer(). Returns the first violation found, depth first.
std::optional<SchemaViolation> validate(const Json& schema, Json& value,
                                        const std::string& field = "");

/// Adds the schema's `default` for each property missing from `object` (top level only).
void apply_defaults(const Json& schema, Json& object);

/// Checks that `schema` is itself well formed in this dialect: known keywords only (a typo such as
/// "maximun" would otherwise be silently ignored), every property described, required names
/// declared, defaults valid. Returns a description of the first problem, or nullopt.
std::optional<std::string> check_schema(const Json& schema, const std::string& where = "");

/// The type as PROTOCOL.md writes it in its tables: "integer", "number or null", "array of string".
std::string describe_type(const Json& schema);

}  // namespace rods::proto
