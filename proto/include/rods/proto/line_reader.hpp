// LineReader: splits a byte stream into NDJSON lines and enforces the line-length limit.
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <string>
#include <string_view>

#include "rods/proto/limits.hpp"

namespace rods::proto {

/// What LineReader::next yields: a complete line, or the report that a line was too long.
struct LineEvent {
  enum class Kind { kLine, kTooLong };
  Kind kind = Kind::kLine;
  std::string text;  // kLine: the line without its "\n" or "\r\n"; kTooLong: empty

  bool is_line() const { return kind == Kind::kLine; }
  bool is_too_long() const { return kind == Kind::kTooLong; }
};

/// Feed it the bytes as they arrive from the socket, in chunks of any size; take complete lines
/// with next(). A line longer than max_line_bytes (not counting its "\n" or "\r\n") is reported
/// once, as soon as the limit is passed (before its newline arrives), and its bytes are dropped
/// up to and including the next "\n"; reading then continues with the following line. Memory
/// stays bounded by max_line_bytes plus the lines already complete and not yet taken.
/// The server closes the connection on kTooLong (PROTOCOL.md); a client may keep reading.
class LineReader {
 public:
  explicit LineReader(std::size_t max_line_bytes = kMaxLineBytes);

  /// Appends raw bytes; never blocks, never throws except std::bad_alloc.
  void feed(std::string_view bytes);

  /// The next complete line or overflow report, in stream order; nullopt when none is ready.
  std::optional<LineEvent> next();

  /// Bytes of the current incomplete line held back waiting for its "\n".
  std::size_t partial_bytes() const { return partial_.size(); }

  /// True while the rest of an overlong line is being dropped.
  bool discarding() const { return discarding_; }

  std::size_t max_line_bytes() const { return max_line_bytes_; }

 private:
  void complete_line();
  void report_too_long();

  std::size_t max_line_bytes_;
  std::string partial_;  // bytes of the line in progress (never more than max_line_bytes_ + 1)
  bool discarding_ = false;
  std::deque<LineEvent> ready_;
};

/// True for a line holding only spaces and tabs (or nothing): the server ignores such lines, so
/// a person typing into `nc` may press Enter freely.
bool is_blank_line(std::string_view line);

}  // namespace rods::proto
