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

/// Exit status of rodctl when the server's reply is not a valid protocol message
/// (EX_PROTOCOL from <sysexits.h>).
inline constexpr int kExitProtocolError = 76;

}  // namespace rods::proto
