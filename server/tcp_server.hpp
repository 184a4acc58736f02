// The acceptor and the connection manager of rodd (the Asio examples' split): accepts clients
// up to the limit, keeps the set of live sessions, fans published snapshots out to them, and
// closes them all on shutdown. Runs on one io thread; the simulation thread only posts to it.
#pragma once

#include "asio.hpp"

#include <memory>
#include <set>
#include <string>

#include "request_handler.hpp"
#include "session.hpp"

namespace rods::server {

class TcpServer final : public SessionHost {
 public:
  // Serves on `acceptor`, already listening (listener.hpp). Of the `max_clients` connections,
  // at most `max_unauthenticated` may be waiting to authenticate (when the handler requires
  // auth): a new connection beyond that, or beyond `max_clients`, closes the oldest one still
  // waiting, so that connections without the token never lock out those with it.
  TcpServer(asio::io_context& io, RequestHandler& handler, asio::ip::tcp::acceptor acceptor,
            int max_clients, SessionLimits limits, int max_unauthenticated = 8);

  unsigned short port() const { return port_; }
  const std::string& host() const { return host_; }

  void start();
  // Thread-safe: posts the snapshot to the io thread, which notifies subscribed sessions.
  void publish(std::shared_ptr<const Snapshot> snapshot);
  // Thread-safe: stops accepting, closes every session once its replies are written (at most
  // `grace_s` later), then lets io.run() return.
  void shut_down(double grace_s = 2.0);

  std::size_t session_count() const { return sessions_.size(); }

  // SessionHost
  asio::io_context& io() override { return io_; }
  RequestHandler& handler() override { return handler_; }
  const SessionLimits& limits() const override { return limits_; }
  void session_closed(const std::shared_ptr<Session>& session) override;

 private:
  void do_accept();
  void refuse(asio::ip::tcp::socket socket, const std::string& why);
  // Makes room for a new connection by closing the oldest one still waiting to authenticate,
  // while the limits are reached; false when none waits.
  void evict_unauthenticated();
  std::size_t live_count() const;
  std::size_t unauthenticated_count() const;
  void maybe_stopped();

  asio::io_context& io_;
  RequestHandler& handler_;
  asio::ip::tcp::acceptor acceptor_;
  std::string host_;
  unsigned short port_ = 0;
  int max_clients_;
  int max_unauthenticated_;
  SessionLimits limits_;
  std::set<std::shared_ptr<Session>> sessions_;
  bool shutting_down_ = false;
  asio::steady_timer grace_timer_;
};

}  // namespace rods::server
