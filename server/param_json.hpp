// Simulation parameters as the protocol sends them: values to and from JSON, the description
// `get` returns, and "did you mean" for misspelt names.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "rods/params.hpp"
#include "rods/proto/json.hpp"

namespace rods::server {

proto::Json param_value_json(const ParamValue& value);
// A JSON boolean, integer, finite number or string as a ParamValue; nullopt for anything else.
std::optional<ParamValue> param_value_from_json(const proto::Json& value);

// The protocol's type name for a parameter: number, integer, boolean or string.
const char* param_json_type(const ParamSpec& spec);
// One entry of `get`'s `parameters` map.
proto::Json describe_param(const ParamSpec& spec, const Params& params);
// What `data.allowed` carries for an out-of-range value: {"minimum":..,"maximum":..} or choices.
proto::Json allowed_json(const ParamSpec& spec);

// " (did you mean \"mu\"?)" for a name within a few edits of a parameter, else "".
std::string did_you_mean_param(std::string_view name);

}  // namespace rods::server
