// Protocol version and the limits every rods server enforces (PROTOCOL.md, "Limits").
#pragma once

#include <cstddef>

namespace rods::proto {

/// The protocol version this codec speaks; negotiated by `hello`.
inline constexpr int kProtocolVersion = 1;

/// Longest client-to-server line, in bytes, not counting the terminating "\n" (or "\r\n").
/// A longer line gets error -32009 and the server closes the connection.
inline constexpr std::size_t kMaxLineBytes = 65536;

/// Longest server-to-client line a client must accept, in bytes. Replies are not bounded by
/// kMaxLineBytes: a `query` for the local field of a large grid can run to megabytes.
inline constexpr std::size_t kMaxServerLineBytes = std::size_t{64} << 20;

/// Deepest nesting of arrays and objects in one message; the top-level object is depth 1.
/// Checked on the raw text before a DOM is built, so a hostile "[[[[..." costs nothing.
inline constexpr int kMaxJsonDepth = 32;

/// Most simultaneous client connections; connection 65 gets error -32010 and is closed.
inline constexpr int kMaxClients = 64;

/// Default idle timeout, in seconds: a session with no complete line received for this long, no
/// request in progress and no subscription gets error -32011 and is closed.
inline constexpr int kIdleTimeoutSeconds = 600;

/// Most items of one `schedule add`. With names and string values of at most 32 bytes (the
/// schema's bounds; the longest parameter name has 27), even that many items of the longest
/// kind fit in one request line of kMaxLineBytes, so the schema and the line cap agree.
inline constexpr std::size_t kMaxScheduleItems = 500;
inline constexpr std::size_t kMaxScheduleNameBytes = 32;

}  // namespace rods::proto
