#include "session.hpp"

#include <spdlog/spdlog.h>

#include "rods/proto/encode.hpp"
#include "rods/proto/request.hpp"

namespace rods::server {

using proto::ErrorCode;
using proto::make_error;
using tcp = asio::ip::tcp;

namespace {

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

bool closes_connection(int code) {
  const proto::ErrorInfo* info = proto::find_error(code);
  return info != nullptr && info->closes_connection;
}

}  // namespace

Session::Session(tcp::socket socket, SessionHost& host)
    : socket_(std::move(socket)),
      host_(host),
      reader_(host.limits().max_line_bytes),
      idle_timer_(host.io()),
      write_timer_(host.io()),
      auth_timer_(host.io()) {
  boost::system::error_code ec;
  const auto endpoint = socket_.remote_endpoint(ec);
  peer_ = ec ? "?" : endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
  state_.peer = peer_;
  socket_.set_option(tcp::no_delay(true), ec);
}

void Session::start() {
  last_line_ = std::chrono::steady_clock::now();
  arm_idle_timer();
  if (!authenticated()) arm_auth_timer();
  do_read();
}

bool Session::authenticated() const {
  return !host_.handler().auth_required() || state_.authenticated;
}

void Session::stop() {
  if (stopped_) return;
  stopped_ = true;
  boost::system::error_code ec;
  idle_timer_.cancel();
  write_timer_.cancel();
  auth_timer_.cancel();
  socket_.shutdown(tcp::socket::shutdown_both, ec);
  socket_.close(ec);
  host_.session_closed(shared_from_this());
}

void Session::close_after_flush() {
  closing_ = true;
  waiting_.clear();
  maybe_finish_closing();
}

void Session::maybe_finish_closing() {
  if (stopped_ || !closing_ || writing_ || !outbox_.empty()) return;
  stop();
}

// ---- Reading -------------------------------------------------------------------------------------

void Session::do_read() {
  if (reading_ || eof_ || closing_ || stopped_) return;
  if (waiting_.size() >= host_.limits().max_waiting_lines) return;  // resumed by process()
  reading_ = true;
  socket_.async_read_some(asio::buffer(buffer_),
                          [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) {
                            self->on_read(ec, n);
                          });
}

void Session::on_read(const boost::system::error_code& ec, std::size_t n) {
  reading_ = false;
  if (stopped_) return;
  if (ec) {
    if (ec == asio::error::eof) {
      // The client closed its sending side: answer what it sent, then close.
      eof_ = true;
      process();
      if (waiting_.empty() && !busy_) close_after_flush();
      return;
    }
    stop();
    return;
  }
  reader_.feed(std::string_view(buffer_.data(), n));
  while (auto event = reader_.next()) {
    if (event->is_too_long()) {
      waiting_.clear();
      send(proto::encode_error(make_error(
          ErrorCode::kLineTooLong,
          "request line longer than " + std::to_string(host_.limits().max_line_bytes) +
              " bytes; send one JSON object per line, each shorter than that (the connection is "
              "closed now)",
          {{"limit", host_.limits().max_line_bytes}})));
      close_after_flush();
      return;
    }
    if (proto::is_blank_line(event->text)) continue;
    last_line_ = std::chrono::steady_clock::now();
    waiting_.push_back(std::move(event->text));
  }
  process();
  do_read();
}

// ---- Handling ------------------------------------------------------------------------------------

void Session::process() {
  while (!busy_ && !closing_ && !stopped_ && !waiting_.empty() &&
         out_bytes_ < host_.limits().pause_handling_bytes) {
    std::string line = std::move(waiting_.front());
    waiting_.pop_front();
    handle_line(line);
  }
  if (eof_ && waiting_.empty() && !busy_ && !closing_) close_after_flush();
}

void Session::handle_line(const std::string& line) {
  RequestHandler& handler = host_.handler();
  proto::ParsedRequest parsed = proto::parse_request(line);
  if (auto* error = std::get_if<RpcError>(&parsed)) {
    if (handler.auth_required() && !state_.authenticated) {
      // Before auth, nothing but the refusal: no hint about what the server would accept.
      send(proto::encode_error(make_error(ErrorCode::kUnauthorized,
                                          "this server requires authentication: send auth with "
                                          "the token from <data-dir>/token first (the connection "
                                          "is closed now)")));
      close_after_flush();
      return;
    }
    if (!error->notification) send(proto::encode_error(*error));
    return;
  }
  proto::Request& request = std::get<proto::Request>(parsed);
  busy_ = true;
  const bool reply = !request.is_notification();
  const Json id = request.reply_id();
  std::weak_ptr<Session> weak = shared_from_this();
  asio::io_context& io = host_.io();
  handler.handle(request, state_, [weak, &io, reply, id](Outcome outcome) {
    asio::post(io, [weak, reply, id, outcome = std::move(outcome)]() mutable {
      if (auto self = weak.lock()) self->finish(reply, id, std::move(outcome));
    });
  });
}

void Session::finish(bool reply, const Json& id, Outcome outcome) {
  busy_ = false;
  if (stopped_) return;
  bool close = false;
  if (auto* error = std::get_if<RpcError>(&outcome)) {
    error->id = id;
    close = closes_connection(error->code);
    if (reply) send(proto::encode_error(*error));
  } else if (reply) {
    send(proto::encode_result(id, std::get<Json>(outcome)));
  }
  if (close) {
    close_after_flush();
    return;
  }
  process();
  do_read();
}

// ---- Writing -------------------------------------------------------------------------------------

void Session::on_snapshot(const std::shared_ptr<const Snapshot>& snapshot) {
  if (stopped_ || closing_ || !state_.subscription) return;
  auto params = host_.handler().notification_for(*snapshot, *state_.subscription);
  if (!params) return;
  if (out_bytes_ > host_.limits().notify_queue_bytes) {
    state_.subscription->dropped += 1;  // the client reads too slowly: never wait for it
    return;
  }
  state_.subscription->dropped = 0;
  send(proto::encode_notification("observables", *params));
}

void Session::send(std::string line) {
  if (stopped_) return;
  out_bytes_ += line.size();
  outbox_.push_back(std::move(line));
  if (out_bytes_ > host_.limits().max_queued_bytes) {
    spdlog::warn("client {} does not read its replies ({} bytes queued): disconnected", peer_, out_bytes_);
    stop();
    return;
  }
  do_write();
}

void Session::do_write() {
  if (writing_ || outbox_.empty() || stopped_) return;
  writing_ = true;
  const std::uint64_t generation = ++write_generation_;
  write_timer_.expires_after(seconds(host_.limits().write_timeout_s));
  write_timer_.async_wait([weak = std::weak_ptr<Session>(shared_from_this()), generation](
                              const boost::system::error_code& ec) {
    if (ec) return;
    if (auto self = weak.lock(); self && self->writing_ && self->write_generation_ == generation) {
      spdlog::warn("client {} stopped reading (a write stalled for {} s): disconnected", self->peer_,
                   self->host_.limits().write_timeout_s);
      self->stop();
    }
  });
  asio::async_write(socket_, asio::buffer(outbox_.front()),
                    [self = shared_from_this()](const boost::system::error_code& ec, std::size_t) {
                      self->writing_ = false;
                      self->write_timer_.cancel();
                      if (self->stopped_) return;
                      if (ec) {
                        self->stop();
                        return;
                      }
                      self->out_bytes_ -= self->outbox_.front().size();
                      self->outbox_.pop_front();
                      self->maybe_finish_closing();
                      if (self->stopped_) return;
                      self->do_write();
                      self->process();
                      self->do_read();
                    });
}

// ---- Idle ----------------------------------------------------------------------------------------

void Session::arm_idle_timer() {
  const auto idle = seconds(host_.limits().idle_timeout_s);
  idle_timer_.expires_at(last_line_ + idle);
  idle_timer_.async_wait([weak = std::weak_ptr<Session>(shared_from_this())](const boost::system::error_code& ec) {
    if (ec) return;
    auto self = weak.lock();
    if (!self || self->stopped_ || self->closing_) return;
    const auto idle_for = std::chrono::steady_clock::now() - self->last_line_;
    // Not idle: a request in progress (a waiting advance), or a listener to notifications.
    if (self->busy_ || self->state_.subscription) self->last_line_ = std::chrono::steady_clock::now();
    if (!self->busy_ && !self->state_.subscription &&
        idle_for >= seconds(self->host_.limits().idle_timeout_s)) {
      self->send(proto::encode_error(make_error(
          ErrorCode::kIdleTimeout,
          "nothing arrived for " + fmt::format("{:g}", self->host_.limits().idle_timeout_s) +
              " s; the connection is closed now; reconnect when needed")));
      self->close_after_flush();
      return;
    }
    self->arm_idle_timer();
  });
}

void Session::arm_auth_timer() {
  auth_timer_.expires_after(seconds(host_.limits().auth_timeout_s));
  auth_timer_.async_wait([weak = std::weak_ptr<Session>(shared_from_this())](const boost::system::error_code& ec) {
    if (ec) return;
    auto self = weak.lock();
    if (!self || self->stopped_ || self->closing_ || self->authenticated()) return;
    self->refuse_unauthenticated("no auth within " + fmt::format("{:g}", self->host_.limits().auth_timeout_s) +
                                 " s of connecting");
  });
}

void Session::refuse_unauthenticated(const std::string& why) {
  if (closing()) return;
  spdlog::warn("client {}: {}: disconnected", peer_, why);
  send(proto::encode_error(make_error(ErrorCode::kUnauthorized,
                                      why + "; send auth with the token from <data-dir>/token first "
                                            "(the connection is closed now)")));
  close_after_flush();
}

}  // namespace rods::server
