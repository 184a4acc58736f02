// The request handler: one validated request in, one outcome out, through a command table with
// an entry for every method of rods::proto::MethodTable::builtin() (checked at construction).
// It knows no sockets: sessions hand it parsed requests and their per-connection state, and it
// talks to the simulation only through SimControl (snapshots to read, commands to queue).
//
// Guards, in order, before dispatch (as Redis's processCommand): authentication (when the server
// listens beyond loopback), shutting down, then the method's own checks.
#pragma once

#include <atomic>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rods/proto/request.hpp"
#include "sim_control.hpp"

namespace rods::server {

struct HandlerConfig {
  bool auth_required = false;   // the server listens on a non-loopback address
  std::string token;            // the token `auth` must present (auth_required only)
  double idle_timeout_s = 600;  // reported by hello
  int max_clients = 64;         // reported by hello
};

// An `observables` subscription of one session.
struct Subscription {
  double interval = 1.0;                  // effective: a multiple of the sampling interval [time]
  std::vector<std::string> observables;   // what each notification carries
  double last_time = 0.0;                 // time of the previous notification (or of subscribe)
  std::int64_t dropped = 0;               // dropped since the previous one sent
};

// What the handler keeps per connection.
struct SessionState {
  bool authenticated = false;
  std::string peer;                       // address:port of the connection, for the log
  std::string client;                     // from hello
  std::optional<Subscription> subscription;
};

class RequestHandler {
 public:
  RequestHandler(SimControl& sim, HandlerConfig config);

  // Handles one request. `done` is called exactly once, possibly before this returns, possibly
  // later from the simulation thread; `session` is only touched before this returns. The
  // outcome of a notification (no id) must be dropped by the caller.
  void handle(const proto::Request& request, SessionState& session, Completion done);

  // The params of an `observables` notification for `subscription` if `snapshot` (a sample)
  // is due for it; updates the subscription's bookkeeping. nullopt when not due.
  std::optional<Json> notification_for(const Snapshot& snapshot, Subscription& subscription) const;

  // Methods with a handler, sorted (what hello reports).
  std::vector<std::string> methods() const;

  bool auth_required() const { return config_.auth_required; }
  // True once a shutdown was accepted (and until its checkpoint failed).
  bool shutting_down() const { return shutting_down_.load(); }

  // Constant-time comparison of two tokens (no early exit on the first differing byte).
  static bool tokens_equal(std::string_view a, std::string_view b);

 private:
  using Method = void (RequestHandler::*)(const proto::Request&, SessionState&, Completion&);

  void hello(const proto::Request&, SessionState&, Completion&);
  void auth(const proto::Request&, SessionState&, Completion&);
  void status(const proto::Request&, SessionState&, Completion&);
  void get(const proto::Request&, SessionState&, Completion&);
  void set(const proto::Request&, SessionState&, Completion&);
  void pause(const proto::Request&, SessionState&, Completion&);
  void resume(const proto::Request&, SessionState&, Completion&);
  void advance(const proto::Request&, SessionState&, Completion&);
  void run_until(const proto::Request&, SessionState&, Completion&);
  void checkpoint(const proto::Request&, SessionState&, Completion&);
  void query(const proto::Request&, SessionState&, Completion&);
  void schedule(const proto::Request&, SessionState&, Completion&);
  void subscribe(const proto::Request&, SessionState&, Completion&);
  void unsubscribe(const proto::Request&, SessionState&, Completion&);
  void shutdown(const proto::Request&, SessionState&, Completion&);

  SimControl& sim_;
  HandlerConfig config_;
  std::map<std::string, Method, std::less<>> table_;
  std::atomic<bool> shutting_down_{false};
};

// Checks one parameter change against the parameter table and `params`; the error names
// `field_prefix` + "name" / "value". Shared by the handler (early answer) and the simulation
// thread (the authoritative check at the boundary).
std::optional<RpcError> check_param_change(const Params& params, const std::string& name,
                                           const ParamValue& value, const std::string& field_prefix);

}  // namespace rods::server
