// Numbers as people type them on a command line (header only: rodd and rodctl both use it).
// Decimal only, finite only: strtod would also take "0x10" (16), "nan" and "inf", which nobody
// types as a parameter value on purpose.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>

namespace rods::cli {

// "12", "-3.5", "1e-3", ".5" → the value; anything else (hex, nan, inf, "1,5", "") → nullopt.
inline std::optional<double> parse_decimal(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value,
                                         std::chars_format::general);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

// "12", "-3" → the value; anything else, or beyond 64 bits → nullopt.
inline std::optional<std::int64_t> parse_decimal_integer(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value, 10);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

}  // namespace rods::cli
