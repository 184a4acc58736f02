#include "json_text.hpp"

#include <algorithm>
#include <cctype>
#include <set>
#include <string>
#include <vector>

namespace rods::proto::detail {
namespace {

bool is_letter(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) != 0;
}

bool equals_ignoring_case(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

// What JavaScript, Python's json module and printf write for non-finite doubles. None is JSON.
bool is_non_finite_word(std::string_view word) {
  return equals_ignoring_case(word, "nan") || equals_ignoring_case(word, "infinity") ||
         equals_ignoring_case(word, "inf");
}

RpcError non_finite_error(std::string_view token, std::size_t byte) {
  return make_error(ErrorCode::kParseError,
                    "non-finite number \"" + std::string(token) + "\" at byte " +
                        std::to_string(byte) +
                        ": NaN and Infinity are not JSON and the protocol accepts only finite "
                        "numbers; send a finite number instead",
                    Json{{"value", std::string(token)}, {"byte", byte}});
}

// The linear pre-scan: depth and non-finite tokens outside strings. Malformed text that passes
// here is left to the real parser, which reports it precisely.
std::optional<RpcError> prescan(std::string_view text, int max_depth) {
  int depth = 0;
  bool in_string = false;
  bool escaped = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      if (++depth > max_depth) {
        return make_error(ErrorCode::kInvalidRequest,
                          "JSON nested deeper than " + std::to_string(max_depth) +
                              " levels (at byte " + std::to_string(i) +
                              "); no request needs more than a few levels, so flatten the "
                              "value",
                          Json{{"limit", max_depth}, {"byte", i}});
      }
    } else if (c == '}' || c == ']') {
      --depth;
    } else if (is_letter(c)) {
      std::size_t end = i;
      while (end < text.size() && is_letter(text[end])) ++end;
      const std::string_view word = text.substr(i, end - i);
      if (is_non_finite_word(word)) {
        const bool negative = i > 0 && text[i - 1] == '-';
        const std::size_t start = negative ? i - 1 : i;
        return non_finite_error(text.substr(start, end - start), start);
      }
      i = end - 1;
    }
  }
  return std::nullopt;
}

// Thrown from the parser callback on the second occurrence of a member name in one object.
struct DuplicateMember {
  std::string name;
};

// "[json.exception.parse_error.101] parse error at line 1, column 9: syntax error ..." ->
// "syntax error ..."; the byte offset is reported separately.
std::string strip_nlohmann_prefix(const std::string& what) {
  std::string text = what;
  if (const auto bracket = text.find("] "); bracket != std::string::npos) {
    text = text.substr(bracket + 2);
  }
  if (const auto colon = text.find(": ");
      colon != std::string::npos && text.compare(0, 11, "parse error") == 0) {
    text = text.substr(colon + 2);
  }
  return text;
}

}  // namespace

std::variant<Json, RpcError> parse_json_text(std::string_view text, int max_depth) {
  if (auto problem = prescan(text, max_depth)) return std::move(*problem);

  std::vector<std::set<std::string>> open_objects;
  const Json::parser_callback_t reject_duplicates =
      [&open_objects](int /*depth*/, Json::parse_event_t event, Json& parsed) {
        switch (event) {
          case Json::parse_event_t::object_start:
            open_objects.emplace_back();
            break;
          case Json::parse_event_t::object_end:
            if (!open_objects.empty()) open_objects.pop_back();
            break;
          case Json::parse_event_t::key:
            if (!open_objects.empty() &&
                !open_objects.back().insert(parsed.get<std::string>()).second) {
              throw DuplicateMember{parsed.get<std::string>()};
            }
            break;
          default:
            break;
        }
        return true;
      };

  try {
    return Json::parse(text.data(), text.data() + text.size(), reject_duplicates);
  } catch (const DuplicateMember& duplicate) {
    return make_error(
        ErrorCode::kInvalidRequest,
        "duplicate member \"" + duplicate.name + "\" in one JSON object; send each member once",
        Json{{"field", duplicate.name}});
  } catch (const Json::parse_error& error) {
    if (text.empty() || std::all_of(text.begin(), text.end(),
                                    [](char c) { return c == ' ' || c == '\t' || c == '\r'; })) {
      return make_error(ErrorCode::kParseError,
                        "empty line: send one JSON-RPC request object per line, e.g. "
                        "{\"jsonrpc\":\"2.0\",\"id\":1,\"method\":\"status\"}");
    }
    return make_error(ErrorCode::kParseError,
                      "malformed JSON at byte " + std::to_string(error.byte) + ": " +
                          strip_nlohmann_prefix(error.what()) +
                          ". Send one complete JSON object per line, e.g. "
                          "{\"jsonrpc\":\"2.0\",\"id\":1,\"method\":\"status\"}",
                      Json{{"byte", error.byte}});
  } catch (const Json::out_of_range& error) {
    // 406: a number literal beyond double range (1e999) would become Infinity. nlohmann names
    // the literal between single quotes.
    const std::string what = error.what();
    const auto open = what.find('\'');
    const auto close = what.rfind('\'');
    std::string literal = (open != std::string::npos && close > open)
                              ? what.substr(open + 1, close - open - 1)
                              : std::string("?");
    constexpr std::size_t kMaxQuoted = 40;  // a 60 KB digit string is not worth echoing
    if (literal.size() > kMaxQuoted) literal = literal.substr(0, kMaxQuoted - 3) + "...";
    return make_error(ErrorCode::kParseError,
                      "number " + literal +
                          " is beyond the range of a double and would be Infinity; the protocol "
                          "accepts only finite numbers (|x| < 1.8e308), so send a finite one",
                      Json{{"value", literal}});
  }
}

}  // namespace rods::proto::detail
