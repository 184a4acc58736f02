#include "listener.hpp"

#include <stdexcept>

namespace rods::server {

using tcp = boost::asio::ip::tcp;

tcp::acceptor listen_on(boost::asio::io_context& io, const std::string& host, unsigned short port) {
  boost::system::error_code ec;
  tcp::resolver resolver(io);
  // Numeric ports only; passive so that an empty or wildcard host means every local address.
  const auto endpoints = resolver.resolve(host, std::to_string(port),
                                          tcp::resolver::numeric_service | tcp::resolver::passive, ec);
  if (ec) throw std::runtime_error("cannot resolve --bind '" + host + "': " + ec.message());
  std::string reasons;
  for (const auto& entry : endpoints) {
    tcp::acceptor acceptor(io);
    const tcp::endpoint endpoint = entry.endpoint();
    acceptor.open(endpoint.protocol(), ec);
    if (!ec) acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
    if (!ec) acceptor.bind(endpoint, ec);
    if (!ec) acceptor.listen(boost::asio::socket_base::max_listen_connections, ec);
    if (!ec) return acceptor;
    reasons += (reasons.empty() ? "" : "; ") + endpoint.address().to_string() + ": " + ec.message();
  }
  throw std::runtime_error(reasons.empty() ? "'" + host + "' resolves to no address" : reasons);
}

}  // namespace rods::server
