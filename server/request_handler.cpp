#include "request_handler.hpp"
#include "rods/build_id.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "param_json.hpp"
#include "record_cadence.hpp"
#include "rods/proto/limits.hpp"
#include "rods/proto/method_table.hpp"

namespace rods::server {
namespace {

using proto::ErrorCode;
using proto::make_error;

Json stress_json(const Stress& s) { return {{"xx", s.xx}, {"zz", s.zz}, {"xz", s.xz}}; }

// Q is undefined for an empty channel: sent as null.
Json q_json(const Observables* o) {
  if (o == nullptr || o->n_rods == 0) return nullptr;
  return o->Q;
}

// The engine measures the director from the z axis; the protocol measures it like a rod's
// angle, from +x towards +z, in (-pi/2, pi/2].
double protocol_director_angle(double from_z) {
  double theta = from_z + 0.5 * std::numbers::pi;
  if (theta > 0.5 * std::numbers::pi) theta -= std::numbers::pi;
  return theta;
}

Json nullable_means(const std::vector<double>& values, const std::vector<std::int64_t>& count) {
  Json out = Json::array();
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k < count.size() && count[k] > 0) out.push_back(values[k]);
    else out.push_back(nullptr);
  }
  return out;
}

Command command_of(Command::Kind kind) {
  Command command;
  command.kind = kind;
  return command;
}

Json with_step(Json result, std::int64_t step, double time) {
  result["step"] = step;
  result["time"] = time;
  return result;
}

}  // namespace

std::optional<RpcError> check_param_change(const Params& params, const std::string& name,
                                           const ParamValue& value, const std::string& prefix) {
  const ParamSpec* spec = find_param_spec(name);
  if (spec == nullptr) {
    return make_error(ErrorCode::kUnknownParameter,
                      "unknown parameter \"" + name + "\"" + did_you_mean_param(name) +
                          "; send get without a name to list all parameters",
                      {{"field", prefix + "name"}, {"value", name}});
  }
  if (!spec->live) {
    return make_error(ErrorCode::kNotSettable,
                      "parameter \"" + name + "\" cannot change while the simulation runs; set it "
                      "in the config of a new run (get lists which parameters are settable)",
                      {{"field", prefix + "name"}, {"value", name}});
  }
  Params next = params;
  try {
    set_param(next, name, value);
    validate(next);
  } catch (const ParamError& err) {
    return make_error(ErrorCode::kOutOfRange, err.what(),
                      {{"field", prefix + "value"}, {"value", param_value_json(value)},
                       {"allowed", allowed_json(*spec)}});
  }
  if (auto why = record_cadence_violation(next, name)) {
    return make_error(ErrorCode::kOutOfRange, *why, {{"field", prefix + "value"}, {"value", param_value_json(value)}});
  }
  return std::nullopt;
}

RequestHandler::RequestHandler(SimControl& sim, HandlerConfig config)
    : sim_(sim), config_(std::move(config)) {
  table_ = {
      {"hello", &RequestHandler::hello},         {"auth", &RequestHandler::auth},
      {"status", &RequestHandler::status},       {"get", &RequestHandler::get},
      {"set", &RequestHandler::set},             {"pause", &RequestHandler::pause},
      {"resume", &RequestHandler::resume},       {"advance", &RequestHandler::advance},
      {"run_until", &RequestHandler::run_until}, {"checkpoint", &RequestHandler::checkpoint},
      {"query", &RequestHandler::query},         {"schedule", &RequestHandler::schedule},
      {"subscribe", &RequestHandler::subscribe}, {"unsubscribe", &RequestHandler::unsubscribe},
      {"shutdown", &RequestHandler::shutdown},
  };
  // Every method of the protocol has a handler, and nothing else does.
  for (const proto::MethodSpec& spec : proto::MethodTable::builtin().methods()) {
    if (!table_.contains(spec.name)) {
      throw std::logic_error("rodd has no handler for protocol method \"" + spec.name + "\"");
    }
  }
  for (const auto& [name, fn] : table_) {
    if (proto::MethodTable::builtin().find(name) == nullptr) {
      throw std::logic_error("rodd handles \"" + name + "\", which the protocol does not define");
    }
  }
}

std::vector<std::string> RequestHandler::methods() const {
  std::vector<std::string> out;
  for (const auto& [name, fn] : table_) out.push_back(name);
  return out;
}

bool RequestHandler::tokens_equal(std::string_view a, std::string_view b) {
  // Time depends only on the length of the expected token `b`, never on where they differ.
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t k = 0; k < b.size(); ++k) {
    const unsigned char x = k < a.size() ? static_cast<unsigned char>(a[k]) : 0;
    diff |= static_cast<unsigned char>(x ^ static_cast<unsigned char>(b[k]));
  }
  return diff == 0;
}

void RequestHandler::handle(const proto::Request& request, SessionState& session, Completion done) {
  const auto it = table_.find(request.method);
  if (it == table_.end()) {  // the codec only yields known methods; a stale table would land here
    done(make_error(ErrorCode::kMethodNotFound, "unknown method \"" + request.method + "\""));
    return;
  }
  if (config_.auth_required && !session.authenticated && request.method != "auth") {
    done(make_error(ErrorCode::kUnauthorized,
                    "this server requires authentication: send auth with the token from "
                    "<data-dir>/token first (the connection is closed now)"));
    return;
  }
  if (shutting_down_.load()) {
    done(make_error(ErrorCode::kShuttingDown,
                    "the server is shutting down; reconnect after rodd has been restarted"));
    return;
  }
  try {
    (this->*(it->second))(request, session, done);
  } catch (const std::exception& err) {
    // Reached only through a bug; the request is refused and the session goes on.
    spdlog::error("internal error handling {}: {}", request.method, err.what());
    if (done) done(make_error(ErrorCode::kInternalError,
                              std::string("internal error: ") + err.what() +
                                  "; check the run with status and report this"));
  }
}

void RequestHandler::hello(const proto::Request& r, SessionState& session, Completion& done) {
  const auto snap = sim_.snapshot();
  const std::int64_t version = r.params.at("protocol_version").get<std::int64_t>();
  if (version != proto::kProtocolVersion) {
    done(make_error(ErrorCode::kIncompatibleVersion,
                    "protocol version " + std::to_string(version) +
                        " is not supported: this server speaks version 1; use a client for "
                        "version 1 or upgrade rodd",
                    {{"field", "protocol_version"}, {"value", version}, {"allowed", {1}}}));
    return;
  }
  if (auto c = r.params.find("client"); c != r.params.end()) {
    session.client = c->get<std::string>();
    // As JSON: a client name cannot forge log lines with newlines or escape codes.
    spdlog::info("client {} is {}", session.peer, Json(session.client).dump());
  }
  Json limits = {{"max_line_bytes", proto::kMaxLineBytes},
                 {"max_depth", proto::kMaxJsonDepth},
                 {"max_clients", config_.max_clients},
                 {"idle_timeout_s", config_.idle_timeout_s}};
  done(with_step({{"protocol_version", proto::kProtocolVersion},
                  {"server", "rodd"},
                  {"build", std::string(rods::build_id())},
                  {"methods", methods()},
                  {"limits", limits}},
                 snap->step, snap->time));
}

void RequestHandler::auth(const proto::Request& r, SessionState& session, Completion& done) {
  const auto snap = sim_.snapshot();
  if (config_.auth_required) {
    if (!tokens_equal(r.params.at("token").get<std::string>(), config_.token)) {
      spdlog::warn("a client sent a wrong token; connection closed");
      done(make_error(ErrorCode::kUnauthorized,
                      "wrong token; send auth with the token from <data-dir>/token on the "
                      "server's machine (the connection is closed now)"));
      return;
    }
    session.authenticated = true;
  }
  done(with_step({{"authenticated", true}, {"required", config_.auth_required}}, snap->step,
                 snap->time));
}

void RequestHandler::status(const proto::Request&, SessionState&, Completion& done) {
  const auto snap = sim_.snapshot();
  const Observables* o = snap->sample.get();
  Json result = {
      {"state", snap->state},
      {"stop_reason", snap->stop_reason.empty() ? Json(nullptr) : Json(snap->stop_reason)},
      {"n_rods", snap->n_rods},
      {"mu", snap->params.mu},
      {"Q", q_json(o)},
      {"sigma", stress_json(o != nullptr ? o->sigma_paper : Stress{})},
      {"n_columns", o != nullptr ? o->n_columns : 0.0},
      {"state_hash", snap->state_hash},
      {"rod_steps_per_s", snap->rod_steps_per_s},
  };
  done(with_step(std::move(result), snap->step, snap->time));
}

void RequestHandler::get(const proto::Request& r, SessionState&, Completion& done) {
  const auto snap = sim_.snapshot();
  Json parameters = Json::object();
  if (auto n = r.params.find("name"); n != r.params.end()) {
    const std::string name = n->get<std::string>();
    const ParamSpec* spec = find_param_spec(name);
    if (spec == nullptr) {
      done(make_error(ErrorCode::kUnknownParameter,
                      "unknown parameter \"" + name + "\"" + did_you_mean_param(name) +
                          "; send get without a name to list all parameters",
                      {{"field", "name"}, {"value", name}}));
      return;
    }
    parameters[name] = describe_param(*spec, snap->params);
  } else {
    for (const ParamSpec& spec : param_specs()) {
      parameters[std::string(spec.name)] = describe_param(spec, snap->params);
    }
  }
  done(with_step({{"parameters", parameters}}, snap->step, snap->time));
}

void RequestHandler::set(const proto::Request& r, SessionState&, Completion& done) {
  const auto snap = sim_.snapshot();
  TimedSet item;
  item.name = r.params.at("name").get<std::string>();
  const auto value = param_value_from_json(r.params.at("value"));
  if (!value) {
    done(make_error(ErrorCode::kOutOfRange, "\"value\" must be a finite number, a boolean or a string",
                    {{"field", "value"}}));
    return;
  }
  item.value = *value;
  // An early, state-free answer for what the parameter table alone decides; the simulation
  // thread checks again at the boundary, against the parameters then in force.
  if (auto err = check_param_change(snap->params, item.name, item.value, "")) {
    done(std::move(*err));
    return;
  }
  if (auto s = r.params.find("at_step"); s != r.params.end()) item.at_step = s->get<std::int64_t>();
  if (auto t = r.params.find("at_time"); t != r.params.end()) item.at_time = t->get<double>();
  Command command;
  command.kind = Command::Kind::kSet;
  command.items.push_back(std::move(item));
  sim_.submit(std::move(command), std::move(done));
}

void RequestHandler::pause(const proto::Request&, SessionState&, Completion& done) {
  sim_.submit(command_of(Command::Kind::kPause), std::move(done));
}

void RequestHandler::resume(const proto::Request&, SessionState&, Completion& done) {
  sim_.submit(command_of(Command::Kind::kResume), std::move(done));
}

void RequestHandler::advance(const proto::Request& r, SessionState&, Completion& done) {
  Command command = command_of(Command::Kind::kAdvance);
  command.duration = r.params.at("duration").get<double>();
  command.wait = r.params.at("wait").get<bool>();
  sim_.submit(std::move(command), std::move(done));
}

void RequestHandler::run_until(const proto::Request& r, SessionState&, Completion& done) {
  Command command = command_of(Command::Kind::kRunUntil);
  command.until = r.params.at("time").get<double>();
  command.wait = r.params.at("wait").get<bool>();
  sim_.submit(std::move(command), std::move(done));
}

void RequestHandler::checkpoint(const proto::Request&, SessionState&, Completion& done) {
  sim_.submit(command_of(Command::Kind::kCheckpoint), std::move(done));
}

void RequestHandler::query(const proto::Request& r, SessionState&, Completion& done) {
  const auto snap = sim_.snapshot();
  const Observables* o = snap->sample.get();
  if (o == nullptr) {
    done(make_error(ErrorCode::kNotAvailable,
                    "no observables sample exists yet (samples are taken every sample_interval = " +
                        format_param_value(snap->params.sample_interval) +
                        " time units while the run goes on); send advance or resume first"));
    return;
  }
  const std::string what = r.params.at("what").get<std::string>();
  const bool all = what == "all";
  Json result = Json::object();
  if (all || what == "nematic") {
    result["nematic"] = {
        {"Q", q_json(o)},
        {"director_angle", o->n_rods > 0 ? Json(protocol_director_angle(o->director_angle)) : Json(nullptr)},
        {"tensor", {{"xx", o->nematic_xx}, {"zz", -o->nematic_xx}, {"xz", o->nematic_xz}}}};
  }
  if (all || what == "stress") {
    result["stress"] = {{"sigma_paper", stress_json(o->sigma_paper)},
                        {"sigma_love", stress_json(o->sigma_love)}};
  }
  if (all || what == "columns") {
    result["columns"] = {{"median", o->n_columns},
                         {"lower_quartile", o->n_columns_q1},
                         {"upper_quartile", o->n_columns_q3},
                         {"z", o->column_z},
                         {"counts", o->column_counts}};
  }
  if (all || what == "field") {
    const Params& p = snap->params;
    const auto nx = o->grid_nx > 0 ? o->grid_nx : p.stress_grid_nx;
    const auto nz = o->grid_nz > 0 ? o->grid_nz : p.stress_grid_nz;
    result["field"] = {{"nx", nx},
                       {"nz", nz},
                       {"x0", -0.5 * p.Lx},
                       {"z0", -0.5 * p.Lz},
                       {"dx", p.Lx / static_cast<double>(nx)},
                       {"dz", p.Lz / static_cast<double>(nz)},
                       {"count", o->field_count},
                       {"sigma_xx", o->field_xx},
                       {"sigma_zz", o->field_zz},
                       {"sigma_xz", o->field_xz}};
  }
  if (all || what == "velocity_profile") {
    result["velocity_profile"] = {{"z", o->profile_z},
                                  {"v_z", nullable_means(o->profile_vz, o->profile_count)},
                                  {"v_x", nullable_means(o->profile_vx, o->profile_count)},
                                  {"count", o->profile_count}};
  }
  done(with_step(std::move(result), o->step, o->time));
}

void RequestHandler::schedule(const proto::Request& r, SessionState&, Completion& done) {
  const std::string action = r.params.at("action").get<std::string>();
  Command command;
  if (action == "list") {
    command.kind = Command::Kind::kScheduleList;
  } else if (action == "clear") {
    command.kind = Command::Kind::kScheduleClear;
  } else {
    command.kind = Command::Kind::kScheduleAdd;
    const auto snap = sim_.snapshot();
    const Json& items = r.params.at("items");
    for (std::size_t k = 0; k < items.size(); ++k) {
      const Json& it = items[k];
      const std::string prefix = "items[" + std::to_string(k) + "].";
      TimedSet item;
      item.name = it.at("name").get<std::string>();
      const auto value = param_value_from_json(it.at("value"));
      if (!value) {
        done(make_error(ErrorCode::kOutOfRange, prefix + "value must be a number, boolean or string",
                        {{"field", prefix + "value"}}));
        return;
      }
      item.value = *value;
      if (auto err = check_param_change(snap->params, item.name, item.value, prefix)) {
        err->message = "items[" + std::to_string(k) + "]: " + err->message + "; nothing was added";
        done(std::move(*err));
        return;
      }
      if (auto s = it.find("at_step"); s != it.end()) item.at_step = s->get<std::int64_t>();
      if (auto t = it.find("at_time"); t != it.end()) item.at_time = t->get<double>();
      command.items.push_back(std::move(item));
    }
  }
  sim_.submit(std::move(command), std::move(done));
}

void RequestHandler::subscribe(const proto::Request& r, SessionState& session, Completion& done) {
  const auto snap = sim_.snapshot();
  Subscription sub;
  const double requested = r.params.at("interval").get<double>();
  const double ds = snap->params.sample_interval;
  // Rounded up to whole sampling intervals; a hair of tolerance so 1.0 / 0.1 stays 10.
  const double samples = std::max(1.0, std::ceil(requested / ds - 1e-9));
  sub.interval = samples * ds;
  if (auto o = r.params.find("observables"); o != r.params.end()) {
    sub.observables = o->get<std::vector<std::string>>();
  } else {
    sub.observables = {"n_rods", "mu", "Q", "sigma", "n_columns", "state_hash", "state",
                       "rod_steps_per_s"};
  }
  sub.last_time = snap->sample ? std::max(snap->sample->time, snap->time - 0.5 * ds) : snap->time;
  const bool replaced = session.subscription.has_value();
  Json observables = sub.observables;
  const double interval = sub.interval;
  session.subscription = std::move(sub);
  done(with_step({{"interval", interval}, {"observables", observables}, {"replaced", replaced}},
                 snap->step, snap->time));
}

void RequestHandler::unsubscribe(const proto::Request&, SessionState& session, Completion& done) {
  const auto snap = sim_.snapshot();
  const bool was = session.subscription.has_value();
  session.subscription.reset();
  done(with_step({{"was_subscribed", was}}, snap->step, snap->time));
}

void RequestHandler::shutdown(const proto::Request& r, SessionState&, Completion& done) {
  Command command = command_of(Command::Kind::kShutdown);
  command.checkpoint = r.params.at("checkpoint").get<bool>();
  shutting_down_.store(true);
  // A failed checkpoint keeps the server running: it takes requests again.
  sim_.submit(std::move(command), [this, done = std::move(done)](Outcome outcome) {
    if (std::holds_alternative<RpcError>(outcome)) shutting_down_.store(false);
    done(std::move(outcome));
  });
}

std::optional<Json> RequestHandler::notification_for(const Snapshot& snap, Subscription& sub) const {
  if (!snap.is_sample || !snap.sample) return std::nullopt;
  const Observables& o = *snap.sample;
  // Due at the first sample at least one interval after the previous notification; half a
  // sampling interval of slack absorbs the rounding of sample times.
  if (o.time - sub.last_time < sub.interval - 0.5 * snap.params.sample_interval) return std::nullopt;
  sub.last_time = o.time;
  Json params = {{"step", o.step}, {"time", o.time}, {"dropped", sub.dropped}};
  for (const std::string& name : sub.observables) {
    if (name == "n_rods") params["n_rods"] = o.n_rods;
    else if (name == "mu") params["mu"] = o.mu;
    else if (name == "Q") params["Q"] = q_json(&o);
    else if (name == "sigma") params["sigma"] = stress_json(o.sigma_paper);
    else if (name == "n_columns") params["n_columns"] = o.n_columns;
    else if (name == "state_hash") params["state_hash"] = snap.state_hash;
    else if (name == "state") params["state"] = snap.state;
    else if (name == "rod_steps_per_s") params["rod_steps_per_s"] = snap.rod_steps_per_s;
  }
  return params;
}

}  // namespace rods::server
