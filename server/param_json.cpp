#include "param_json.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "rods/nearest_name.hpp"

namespace rods::server {

using proto::Json;

Json param_value_json(const ParamValue& value) {
  return std::visit([](const auto& v) { return Json(v); }, value);
}

std::optional<ParamValue> param_value_from_json(const Json& value) {
  if (value.is_boolean()) return ParamValue{value.get<bool>()};
  if (value.is_number_integer()) {
    if (value.is_number_unsigned() &&
        value.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      return ParamValue{static_cast<double>(value.get<std::uint64_t>())};
    }
    return ParamValue{value.get<std::int64_t>()};
  }
  if (value.is_number_float()) {
    const double d = value.get<double>();
    if (!std::isfinite(d)) return std::nullopt;
    return ParamValue{d};
  }
  if (value.is_string()) return ParamValue{value.get<std::string>()};
  return std::nullopt;
}

const char* param_json_type(const ParamSpec& spec) {
  switch (spec.type) {
    case ParamType::kBool: return "boolean";
    case ParamType::kInt: return "integer";
    case ParamType::kReal: return "number";
    case ParamType::kEnum: return "string";
  }
  return "string";
}

Json allowed_json(const ParamSpec& spec) {
  Json out = Json::object();
  switch (spec.type) {
    case ParamType::kBool:
      return Json::array({true, false});
    case ParamType::kEnum: {
      Json choices = Json::array();
      for (auto c : spec.choices) choices.push_back(std::string(c));
      return choices;
    }
    case ParamType::kInt:
    case ParamType::kReal:
      out[spec.min_exclusive ? "exclusiveMinimum" : "minimum"] = spec.min;
      if (std::isfinite(spec.max)) out["maximum"] = spec.max;
      return out;
  }
  return out;
}

Json describe_param(const ParamSpec& spec, const Params& params) {
  Json d = Json::object();
  d["value"] = param_value_json(get_param(params, spec.name));
  d["type"] = param_json_type(spec);
  d["unit"] = std::string(spec.unit);
  d["settable"] = spec.live;
  if (spec.type == ParamType::kInt || spec.type == ParamType::kReal) {
    if (std::isfinite(spec.min)) d["minimum"] = spec.min;
    if (spec.min_exclusive) d["exclusive_minimum"] = true;
    if (std::isfinite(spec.max)) d["maximum"] = spec.max;
  }
  if (spec.type == ParamType::kEnum) {
    Json choices = Json::array();
    for (auto c : spec.choices) choices.push_back(std::string(c));
    d["choices"] = choices;
  }
  d["description"] = std::string(spec.description);
  return d;
}

std::string did_you_mean_param(std::string_view name) {
  std::vector<std::string_view> names;
  for (const ParamSpec& spec : param_specs()) names.push_back(spec.name);
  const auto best = nearest_name(name, names);
  return best ? " (did you mean \"" + *best + "\"?)" : "";
}

}  // namespace rods::server
