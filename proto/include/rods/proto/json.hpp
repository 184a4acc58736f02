// The JSON value type of the protocol and its one-line serialization.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace rods::proto {

/// A JSON value (nlohmann::json: objects are maps sorted by key, numbers are int64, uint64 or
/// double). Every value that crosses the wire is one of these.
using Json = nlohmann::json;

/// Serializes `value` compactly on one line (no newline). Never throws: invalid UTF-8 inside
/// strings is replaced by U+FFFD, and a non-finite double is written as `null` (PROTOCOL.md,
/// "Numbers": an undefined quantity such as Q of an empty channel is sent as null).
std::string dump_compact(const Json& value);

}  // namespace rods::proto
