#include "rods/proto/line_reader.hpp"

#include <utility>

namespace rods::proto {

LineReader::LineReader(std::size_t max_line_bytes) : max_line_bytes_(max_line_bytes) {}

void LineReader::feed(std::string_view bytes) {
  while (!bytes.empty()) {
    const std::size_t newline = bytes.find('\n');
    if (discarding_) {
      // Dropping the rest of an overlong line, which was already reported.
      if (newline == std::string_view::npos) return;
      bytes.remove_prefix(newline + 1);
      discarding_ = false;
      continue;
    }
    const std::string_view piece = bytes.substr(0, newline);  // without the '\n'
    // The line may be max_line_bytes_ long plus a '\r' that turns out to precede '\n', so the
    // partial line may briefly hold max_line_bytes_ + 1 bytes if the last of them is '\r'.
    const std::size_t length = partial_.size() + piece.size();
    const bool ends_with_cr =
        !piece.empty() ? piece.back() == '\r' : (!partial_.empty() && partial_.back() == '\r');
    const std::size_t content =
        (ends_with_cr && newline != std::string_view::npos) ? length - 1 : length;
    const bool too_long = newline != std::string_view::npos
                              ? content > max_line_bytes_
                              : length > max_line_bytes_ + (ends_with_cr ? 1 : 0);
    if (too_long) {
      report_too_long();
      if (newline == std::string_view::npos) {
        discarding_ = true;
        return;
      }
      bytes.remove_prefix(newline + 1);
      continue;
    }
    partial_.append(piece);
    if (newline == std::string_view::npos) return;
    complete_line();
    bytes.remove_prefix(newline + 1);
  }
}

std::optional<LineEvent> LineReader::next() {
  if (ready_.empty()) return std::nullopt;
  LineEvent event = std::move(ready_.front());
  ready_.pop_front();
  return event;
}

void LineReader::complete_line() {
  if (!partial_.empty() && partial_.back() == '\r') partial_.pop_back();
  ready_.push_back(LineEvent{LineEvent::Kind::kLine, std::move(partial_)});
  partial_.clear();
}

void LineReader::report_too_long() {
  partial_.clear();
  partial_.shrink_to_fit();  // an attacker's 64 KiB should not stay allocated per session
  ready_.push_back(LineEvent{LineEvent::Kind::kTooLong, {}});
}

bool is_blank_line(std::string_view line) {
  return line.find_first_not_of(" \t") == std::string_view::npos;
}

}  // namespace rods::proto
