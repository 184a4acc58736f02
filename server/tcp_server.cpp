#include "tcp_server.hpp"

#include <spdlog/spdlog.h>

#include "rods/proto/encode.hpp"

namespace rods::server {

using tcp = asio::ip::tcp;

TcpServer::TcpServer(asio::io_context& io, RequestHandler& handler, tcp::acceptor acceptor,
                     int max_clients, SessionLimits limits, int max_unauthenticated)
    : io_(io),
      handler_(handler),
      acceptor_(std::move(acceptor)),
      max_clients_(max_clients),
      max_unauthenticated_(max_unauthenticated),
      limits_(limits),
      grace_timer_(io) {
  const tcp::endpoint bound = acceptor_.local_endpoint();
  host_ = bound.address().to_string();
  port_ = bound.port();
}

void TcpServer::start() { do_accept(); }

void TcpServer::do_accept() {
  acceptor_.async_accept([this](const boost::system::error_code& ec, tcp::socket socket) {
    if (shutting_down_ || !acceptor_.is_open()) return;
    if (!ec) {
      if (handler_.auth_required()) evict_unauthenticated();
      if (static_cast<int>(live_count()) >= max_clients_) {
        refuse(std::move(socket), std::to_string(max_clients_) +
                                      " clients are already connected; close one and retry");
      } else {
        auto session = std::make_shared<Session>(std::move(socket), *this);
        sessions_.insert(session);
        spdlog::debug("client {} connected ({} now)", session->peer(), sessions_.size());
        session->start();
      }
    } else if (ec != asio::error::operation_aborted) {
      spdlog::warn("accept failed: {}", ec.message());  // e.g. out of file descriptors: go on
    }
    do_accept();
  });
}

std::size_t TcpServer::live_count() const {
  std::size_t n = 0;
  for (const auto& s : sessions_) n += s->closing() ? 0 : 1;
  return n;
}

std::size_t TcpServer::unauthenticated_count() const {
  std::size_t n = 0;
  for (const auto& s : sessions_) n += s->closing() || s->authenticated() ? 0 : 1;
  return n;
}

void TcpServer::evict_unauthenticated() {
  while (static_cast<int>(unauthenticated_count()) >= max_unauthenticated_ ||
         static_cast<int>(live_count()) >= max_clients_) {
    std::shared_ptr<Session> oldest;
    for (const auto& s : sessions_) {
      if (s->closing() || s->authenticated()) continue;
      if (!oldest || s->connected_at() < oldest->connected_at()) oldest = s;
    }
    if (!oldest) return;
    oldest->refuse_unauthenticated("a newer connection needs the slot of the oldest one waiting to "
                                   "authenticate (at most " + std::to_string(max_unauthenticated_) + " may wait)");
  }
}

void TcpServer::refuse(tcp::socket socket, const std::string& why) {
  auto s = std::make_shared<tcp::socket>(std::move(socket));
  auto line = std::make_shared<std::string>(
      proto::encode_error(proto::make_error(proto::ErrorCode::kTooManyClients, why)));
  spdlog::warn("refused a client: {} ({} connected)", why, sessions_.size());
  asio::async_write(*s, asio::buffer(*line), [s, line](const boost::system::error_code&, std::size_t) {
    boost::system::error_code ignored;
    s->shutdown(tcp::socket::shutdown_both, ignored);
    s->close(ignored);
  });
}

void TcpServer::session_closed(const std::shared_ptr<Session>& session) {
  if (sessions_.erase(session) > 0) spdlog::debug("client {} disconnected", session->peer());
  maybe_stopped();
}

void TcpServer::publish(std::shared_ptr<const Snapshot> snapshot) {
  if (!snapshot->is_sample) return;  // notifications go out at samples only
  asio::post(io_, [this, snapshot = std::move(snapshot)] {
    if (shutting_down_) return;
    // Copy: a session may close (and leave the set) while being notified.
    const auto sessions = sessions_;
    for (const auto& s : sessions) s->on_snapshot(snapshot);
  });
}

void TcpServer::shut_down(double grace_s) {
  asio::post(io_, [this, grace_s] {
    if (shutting_down_) return;
    shutting_down_ = true;
    boost::system::error_code ec;
    acceptor_.close(ec);
    const auto sessions = sessions_;
    for (const auto& s : sessions) s->close_after_flush();
    grace_timer_.expires_after(std::chrono::milliseconds(static_cast<int>(grace_s * 1000)));
    grace_timer_.async_wait([this](const boost::system::error_code& e) {
      if (e) return;
      const auto left = sessions_;
      for (const auto& s : left) s->stop();
      io_.stop();
    });
    maybe_stopped();
  });
}

void TcpServer::maybe_stopped() {
  if (shutting_down_ && sessions_.empty()) {
    grace_timer_.cancel();
    io_.stop();
  }
}

}  // namespace rods::server
