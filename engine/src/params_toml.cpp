// TOML reading and writing of Params (toml++). Flat keys, named as in the parameter table.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "rods/params.hpp"

namespace rods {

Params params_from_toml(std::string_view text, std::string_view source_name) {
  toml::table table;
  try {
    table = toml::parse(text, source_name);
  } catch (const toml::parse_error& err) {
    std::ostringstream msg;
    msg << source_name << ":" << err.source().begin.line << ":" << err.source().begin.column
        << ": TOML syntax error: " << err.description();
    throw ParamError("", "", "valid TOML", msg.str());
  }
  Params params;
  for (const auto& [key, node] : table) {
    const std::string name(key.str());
    const ParamSpec* spec = find_param_spec(name);
    if (spec == nullptr) {
      // Let the table produce the message with the list of known keys.
      try {
        get_param(params, name);
      } catch (const ParamError& err) {
        throw ParamError(name, "", err.allowed(),
                         std::string(source_name) + ": " + err.what());
      }
    }
    ParamValue value;
    if (auto b = node.value_exact<bool>()) value = *b;
    else if (auto i = node.value_exact<std::int64_t>()) value = *i;
    else if (auto d = node.value_exact<double>()) value = *d;
    else if (auto s = node.value_exact<std::string>()) value = *s;
    else {
      throw ParamError(name, "", allowed_text(*spec),
                       std::string(source_name) + ": parameter '" + name +
                           "' must be a single value (allowed: " + allowed_text(*spec) +
                           "), got a " + std::string(toml::impl::node_type_friendly_names[
                               static_cast<int>(node.type())]));
    }
    try {
      set_param(params, name, value);
    } catch (const ParamError& err) {
      throw ParamError(err.key(), err.value(), err.allowed(),
                       std::string(source_name) + ": " + err.what());
    }
  }
  try {
    validate(params);
  } catch (const ParamError& err) {
    throw ParamError(err.key(), err.value(), err.allowed(),
                     std::string(source_name) + ": " + err.what());
  }
  return params;
}

Params params_from_toml_file(const std::string& path) {
  // A config is a small regular file: a directory would otherwise read as empty (all defaults)
  // and /dev/zero or a FIFO would be read without bound.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::is_regular_file(status)) {
    throw ParamError("", path, "a regular TOML file",
                     "config file '" + path + "' is not a regular file" +
                         (std::filesystem::is_directory(status) ? " (it is a directory)" : "") +
                         "; give the path of a TOML file (rodd --print-config writes one)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParamError("", path, "a readable TOML file", "cannot open config file '" + path + "'");
  std::string text(kMaxConfigBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxConfigBytes) {
    throw ParamError("", path, "at most " + std::to_string(kMaxConfigBytes) + " bytes",
                     "config file '" + path + "' is larger than " + std::to_string(kMaxConfigBytes) +
                         " bytes; a config holds one short line per parameter");
  }
  return params_from_toml(text, path);
}

std::string params_to_toml(const Params& params) {
  std::ostringstream out;
  out << "# rods parameters (MODEL.md); every key optional, defaults built in\n";
  for (const ParamSpec& spec : param_specs()) {
    out << "# " << spec.description;
    if (!spec.unit.empty()) out << " [" << spec.unit << "]";
    out << "; allowed " << allowed_text(spec) << (spec.live ? "; live" : "") << "\n";
    out << spec.name << " = " << format_param_value(get_param(params, spec.name)) << "\n";
  }
  return out.str();
}

}  // namespace rods
