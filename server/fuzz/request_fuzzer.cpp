// libFuzzer target over what a client can reach: the line reader (any chunking), the request
// parser and the dispatcher (against a stub engine). Properties beyond "no crash": every reply
// the server would send is one line that a client parses as a protocol reply, and a
// notification (no id) never gets one.
//
// Build with clang: cmake -DRODS_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ ..., then
//   build-fuzz/bin/rods_request_fuzzer build-fuzz/fuzz-corpus   (seeded from proto/golden)
// The normal build replays the seeds and server/fuzz/corpus/ in a ctest (request_fuzz_replay).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "request_handler.hpp"
#include "rods/proto/encode.hpp"
#include "rods/proto/line_reader.hpp"
#include "rods/proto/request.hpp"
#include "rods/proto/response.hpp"
#include "stub_sim.hpp"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

// What the session would send for one line, checked as a client would read it.
void handle_line(rods::server::RequestHandler& handler, rods::server::SessionState& session,
                 const std::string& line) {
  using namespace rods;
  if (proto::is_blank_line(line)) return;
  proto::ParsedRequest parsed = proto::parse_request(line);
  std::string reply;
  if (auto* error = std::get_if<proto::RpcError>(&parsed)) {
    if (!error->notification) reply = proto::encode_error(*error);
  } else {
    const proto::Request& request = std::get<proto::Request>(parsed);
    bool called = false;
    handler.handle(request, session, [&](server::Outcome outcome) {
      check(!called);  // exactly once
      called = true;
      if (request.is_notification()) return;
      if (auto* e = std::get_if<proto::RpcError>(&outcome)) {
        e->id = request.reply_id();
        reply = proto::encode_error(*e);
      } else {
        reply = proto::encode_result(request.reply_id(), std::get<proto::Json>(outcome));
      }
    });
    check(called);  // the stub completes every command at once
  }
  if (reply.empty()) return;
  check(reply.back() == '\n' && reply.find('\n') == reply.size() - 1);
  const proto::ServerMessage message = proto::parse_response(std::string_view(reply).substr(0, reply.size() - 1));
  check(std::holds_alternative<proto::Response>(message));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rods;
  static server::StubSim sim;
  static server::RequestHandler open_handler(sim, {});
  static server::RequestHandler token_handler(sim, {.auth_required = true, .token = "0123456789abcdef"});
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  // The first byte chooses the chunk size the bytes arrive in and whether auth is required.
  const std::size_t chunk = size > 0 ? 1 + (data[0] & 0x3f) : 1;
  server::RequestHandler& handler = (size > 0 && (data[0] & 0x40)) ? token_handler : open_handler;
  server::SessionState session;
  for (const std::size_t limit : {proto::kMaxLineBytes, std::size_t{64}}) {
    proto::LineReader reader(limit);
    for (std::size_t at = 0; at < bytes.size(); at += chunk) {
      reader.feed(bytes.substr(at, chunk));
      while (auto event = reader.next()) {
        check(event->is_too_long() || event->text.size() <= limit);
        if (event->is_line()) handle_line(handler, session, event->text);
      }
      check(reader.partial_bytes() <= limit + 1);
    }
  }
  // The whole input as one line, as a session would see it without framing.
  handle_line(handler, session, std::string(bytes.substr(0, bytes.find('\n'))));
  return 0;
}
