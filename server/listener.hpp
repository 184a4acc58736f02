// The daemon's listening socket, opened before anything is written to the data directory, so a
// start that cannot listen leaves the directory as it found it (issue 14 item 8).
#pragma once

#include "asio.hpp"

#include <string>

namespace rods::server {

// Resolves `host` (an address, or a name such as "localhost") and listens on the first of its
// addresses that binds, at `port` (0: a free one). Throws std::runtime_error naming the host,
// the port and the system's reason.
boost::asio::ip::tcp::acceptor listen_on(boost::asio::io_context& io, const std::string& host,
                                         unsigned short port);

}  // namespace rods::server
