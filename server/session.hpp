// One client connection (Asio's "connection"): reads bytes into a LineReader, hands each complete
// line to the request handler in order, one request at a time, and writes replies and
// notifications through a bounded queue. Everything here runs on the io thread; completions
// from the simulation thread are posted back to it.
//
// Bounds (PROTOCOL.md "Limits"): a line longer than the limit gets -32009 and the connection is
// closed; while a request is in progress or many lines wait, the socket is not read (TCP pushes
// back on the client); notifications are dropped (and counted) while the client has not read
// what is queued; a write that does not finish within the write timeout, or a queue beyond
// the hard cap, disconnects the slow reader; a session idle for the idle timeout is closed.
#pragma once

#include "asio.hpp"

#include <array>
#include <chrono>
#include <cstddef>
#include <deque>
#include <memory>
#include <string>

#include "request_handler.hpp"
#include "rods/proto/line_reader.hpp"

namespace rods::server {

namespace asio = boost::asio;

struct SessionLimits {
  std::size_t max_line_bytes = 65536;
  double idle_timeout_s = 600.0;
  double write_timeout_s = 30.0;          // one reply or notification must go out within this
  std::size_t notify_queue_bytes = 1 << 20;   // notifications are dropped beyond this backlog
  std::size_t pause_handling_bytes = 4 << 20; // no new request is handled beyond this backlog
  std::size_t max_queued_bytes = (std::size_t{64} << 20) + (1 << 20);  // disconnect beyond
  std::size_t max_waiting_lines = 256;    // stop reading while this many requests wait
  // Off loopback a connection must authenticate this soon, so that silent connections cannot
  // hold the client slots for the idle timeout (TcpServer also caps how many may be waiting).
  double auth_timeout_s = 10.0;
};

class Session;

// What a session needs from the server that owns it.
class SessionHost {
 public:
  virtual ~SessionHost() = default;
  virtual asio::io_context& io() = 0;
  virtual RequestHandler& handler() = 0;
  virtual const SessionLimits& limits() const = 0;
  virtual void session_closed(const std::shared_ptr<Session>& session) = 0;
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(asio::ip::tcp::socket socket, SessionHost& host);

  void start();
  // Closes at once (queued data is dropped).
  void stop();
  // Stops reading and handling; closes once the queued replies are written.
  void close_after_flush();
  // Sends an `observables` notification if this session's subscription wants this sample.
  void on_snapshot(const std::shared_ptr<const Snapshot>& snapshot);

  const std::string& peer() const { return peer_; }
  // False while the server requires a token this connection has not sent yet.
  bool authenticated() const;
  // True once it is being closed (it no longer counts against the server's limits).
  bool closing() const { return closing_ || stopped_; }
  std::chrono::steady_clock::time_point connected_at() const { return connected_at_; }
  // Closes a connection that has not authenticated, telling it why.
  void refuse_unauthenticated(const std::string& why);

 private:
  void do_read();
  void on_read(const boost::system::error_code& ec, std::size_t n);
  void process();
  void handle_line(const std::string& line);
  void finish(bool reply, const Json& id, Outcome outcome);
  void send(std::string line);
  void do_write();
  void arm_idle_timer();
  void arm_auth_timer();
  void maybe_finish_closing();

  asio::ip::tcp::socket socket_;
  SessionHost& host_;
  std::string peer_;
  proto::LineReader reader_;
  std::array<char, 16384> buffer_{};
  std::deque<std::string> waiting_;     // complete lines not yet handled
  std::deque<std::string> outbox_;      // lines not yet written
  std::size_t out_bytes_ = 0;
  SessionState state_;
  bool reading_ = false;
  bool writing_ = false;
  std::uint64_t write_generation_ = 0;  // which write the write timer watches
  bool busy_ = false;                   // a request is in progress
  bool eof_ = false;                    // the client closed its sending side
  bool closing_ = false;                // close once the outbox is empty
  bool stopped_ = false;
  asio::steady_timer idle_timer_;
  asio::steady_timer write_timer_;
  asio::steady_timer auth_timer_;
  std::chrono::steady_clock::time_point last_line_;
  std::chrono::steady_clock::time_point connected_at_ = std::chrono::steady_clock::now();
};

}  // namespace rods::server
