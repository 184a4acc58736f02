// Turning one line of text into a JSON value under the protocol's limits (internal; shared by
// the request and the response parsers).
#pragma once

#include <string_view>
#include <variant>

#include "rods/proto/error.hpp"
#include "rods/proto/json.hpp"

namespace rods::proto::detail {

/// Parses `text` as one JSON value. Before anything is allocated, a linear scan of the raw text
/// rejects nesting deeper than `max_depth` (-32600) and the non-JSON tokens NaN/Infinity
/// (-32700). The parse itself rejects syntax errors and numbers beyond double range (-32700)
/// and duplicate member names (-32600). Errors carry a null id.
std::variant<Json, RpcError> parse_json_text(std::string_view text, int max_depth);

}  // namespace rods::proto::detail
