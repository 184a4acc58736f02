#include "sim_runner.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <csignal>
#include <limits>
#include <set>
#include <stdexcept>

#include "batch_eta.hpp"
#include "rods/time_step_advice.hpp"
#include "exit_codes.hpp"
#include "param_json.hpp"
#include "request_handler.hpp"
#include "sample_json.hpp"
#include "signals.hpp"

namespace rods::server {
namespace {

using proto::ErrorCode;
using proto::make_error;

// Autosaves fall on multiples of the interval, so a restarted run keeps the same rhythm.
double next_autosave_after(double time, double dt, double every) {
  if (!(every > 0)) return std::numeric_limits<double>::infinity();
  return (std::floor((time + 0.5 * dt) / every) + 1.0) * every;
}

// A step hook or checkpoint extension that failed in batch mode (RunnerOptions::batch).
struct HookFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

RpcError stopped_error(const std::string& reason) {
  return make_error(ErrorCode::kSimulationStopped,
                    "the simulation stopped on an error (" + reason +
                        "); only reads and shutdown with \"checkpoint\": false are accepted; "
                        "restart rodd from the last checkpoint (--restart auto)");
}

}  // namespace

// ---- DaemonState --------------------------------------------------------------------------------

std::string DaemonState::encode() const {
  Json j = {{"version", 1},
            {"pending", pending.save()},
            {"paused", paused},
            {"target_time", target_time ? Json(*target_time) : Json(nullptr)},
            {"journal", {{"bytes", journal_bytes}, {"entries", journal_entries}}}};
  if (set_options) j["set_options"] = *set_options;
  return j.dump();
}

DaemonState DaemonState::decode(const std::string& text) {
  DaemonState s;
  try {
    const Json j = Json::parse(text);
    if (j.at("version").get<int>() != 1) throw std::invalid_argument("unknown daemon.state version");
    s.pending = PendingChanges::load(j.at("pending"));
    s.paused = j.at("paused").get<bool>();
    if (!j.at("target_time").is_null()) s.target_time = j.at("target_time").get<double>();
    s.journal_bytes = j.at("journal").at("bytes").get<std::uint64_t>();
    s.journal_entries = j.at("journal").at("entries").get<std::int64_t>();
    if (j.contains("set_options")) s.set_options = j.at("set_options").get<std::vector<std::string>>();
  } catch (const Json::exception& err) {
    throw std::invalid_argument(std::string("checkpoint extension daemon.state is damaged: ") + err.what());
  }
  return s;
}

// ---- SimRunner ----------------------------------------------------------------------------------

SimRunner::SimRunner(World world, RunnerOptions options, CheckpointWriter* writer, Journal* journal,
                     DaemonState restored)
    : world_(std::move(world)),
      options_(std::move(options)),
      writer_(writer),
      journal_(journal),
      pending_(std::move(restored.pending)),
      sample_(std::move(restored.sample)) {
  const WorldState& s = world_.state();
  const double dt = world_.params().dt;
  if (options_.batch) {
    mode_ = Mode::kRunning;
    restored.target_time.reset();
  } else {
    mode_ = (restored.paused || options_.start_paused) ? Mode::kPaused : Mode::kRunning;
  }
  std::optional<double> target = restored.target_time ? restored.target_time : options_.pause_at;
  if (options_.pause_at_step) {
    const std::int64_t at = std::max(*options_.pause_at_step, s.step);
    target_ = Target{at, s.time_at(at, dt), s.step, s.time, {}, /*by_step=*/true};
  } else if (target) {
    const std::int64_t steps = steps_between(s.time, *target, dt);
    // Batch mode ends at its target even when that is this boundary.
    if (steps > 0 || options_.batch) target_ = Target{s.step + steps, *target, s.step, s.time, {}, false};
  }
  set_options_ = std::move(restored.set_options);
  // Changes that a checkpoint from another build resolved before this boundary apply at once.
  next_autosave_ = next_autosave_after(s.time, dt, options_.autosave_every);
  rate_rod_steps_ = world_.timings().rod_steps;
  publish(false);
}

SimRunner::~SimRunner() {
  request_stop();
  if (thread_.joinable()) thread_.join();
}

void SimRunner::on_publish(std::function<void(const std::shared_ptr<const Snapshot>&)> listener) {
  publish_listener_ = std::move(listener);
}
void SimRunner::on_exit(std::function<void()> listener) { exit_listener_ = std::move(listener); }
void SimRunner::after_step(std::function<void(const World&)> hook) { after_step_ = std::move(hook); }
void SimRunner::add_extensions(std::function<void(std::map<std::string, std::string>&)> provider) {
  extensions_ = std::move(provider);
}

void SimRunner::on_journal(std::function<void(std::int64_t, double, const std::string&)> hook) {
  journal_hook_ = std::move(hook);
}

void SimRunner::start() {
  thread_ = std::thread([this] { run(); });
}

int SimRunner::run_here() {
  run();
  return exit_code_;
}

void SimRunner::request_stop() {
  stop_requested_.store(true);
  queue_cv_.notify_all();
}

int SimRunner::join() {
  if (thread_.joinable()) thread_.join();
  return exit_code_;
}

std::shared_ptr<const Snapshot> SimRunner::snapshot() const {
  std::lock_guard lock(snapshot_mutex_);
  return snapshot_;
}

void SimRunner::submit(Command command, Completion done) {
  {
    std::lock_guard lock(queue_mutex_);
    queue_.emplace_back(std::move(command), std::move(done));
    has_commands_.store(true, std::memory_order_release);
  }
  queue_cv_.notify_all();
}

const char* SimRunner::state_name() const {
  if (stopped_) return "stopped";
  return mode_ == Mode::kRunning ? "running" : "paused";
}

double SimRunner::time_of_boundary(std::int64_t step) const {
  const WorldState& s = world_.state();
  return s.time_at(step, world_.params().dt);
}

Json SimRunner::stamp(Json result) const {
  result["step"] = world_.state().step;
  result["time"] = world_.state().time;
  return result;
}

void SimRunner::journal(Json entry) {
  entry["step"] = world_.state().step;
  entry["time"] = world_.state().time;
  if (journal_hook_) {
    try {
      // The record keeps lines of at most 1023 bytes: a long schedule is summarized there.
      Json brief = entry;
      if (brief.contains("items") && brief.dump().size() > 1000) brief["items"] = brief["items"].size();
      journal_hook_(world_.state().step, world_.state().time, brief.dump());
    } catch (const std::exception& err) {
      spdlog::error("journal hook: {}", err.what());
    }
  }
  if (journal_ == nullptr) return;
  try {
    journal_->append(std::move(entry));
  } catch (const std::exception& err) {
    spdlog::error("{}", err.what());
  }
}

// ---- The loop ----------------------------------------------------------------------------------

void SimRunner::run() {
  spdlog::info("simulation {}: step {} t={:.6g}, {} rods, {}", options_.batch ? "loop" : "thread",
               world_.state().step, world_.state().time, world_.state().rods.size(), state_name());
  try {
    loop();
  } catch (const HookFailure& failure) {
    spdlog::error("{} (at step {}); stopping without a new checkpoint, so that --restart auto "
                  "resumes from the last one with a seamless record", failure.what(), world_.state().step);
    finish(End::kHookFailed, kExitCantCreate);
  }
  publish(false);
  spdlog::info("simulation {} ends at step {} t={:.6g}", options_.batch ? "loop" : "thread",
               world_.state().step, world_.state().time);
  if (exit_listener_) exit_listener_();
}

void SimRunner::finish(End end, int exit_code) {
  end_ = end;
  exit_code_ = exit_code;
  exit_ = true;
}

void SimRunner::loop() {
  while (!exit_) {
    boundary();
    if (exit_) break;
    if (mode_ == Mode::kRunning && !stopped_) {
      try {
        world_.step();
      } catch (const SimulationError& err) {
        stopped_ = true;
        stop_reason_ = err.what();
        mode_ = Mode::kPaused;
        if (options_.batch) {
          // The error names its step; analysis/scan reads this line as it is.
          spdlog::error("simulation stopped: {}; the last checkpoint stays valid", stop_reason_);
          finish(End::kSimulationError, kExitSoftware);
          break;
        }
        spdlog::error("simulation stopped at step {}: {}; reads and shutdown still work; the last "
                      "checkpoint stays valid", world_.state().step, stop_reason_);
        if (target_ && target_->waiter) reply(target_->waiter, stopped_error(stop_reason_));
        target_.reset();
        publish(false);
        continue;
      }
      if (after_step_) {
        try {
          after_step_(world_);
        } catch (const std::exception& err) {
          if (options_.batch) throw HookFailure(err.what());
          if (!after_step_failed_) spdlog::error("step hook failed (the run goes on): {}", err.what());
          after_step_failed_ = true;
        }
      }
      if (world_.sampled_last_step()) {
        publish(true);
      } else if ((world_.state().step & 63) == 0 && Clock::now() - last_publish_ > std::chrono::seconds(1)) {
        publish(false);
      }
      if ((world_.state().step & 63) == 0) log_progress();
    } else {
      std::unique_lock lock(queue_mutex_);
      queue_cv_.wait_for(lock, std::chrono::milliseconds(50), [this] {
        return has_commands_.load() || stop_requested_.load();
      });
    }
  }
}

void SimRunner::boundary() {
  const std::int64_t step = world_.state().step;
  if (pending_.next_step() <= step) apply_due_changes();
  if (has_commands_.load(std::memory_order_acquire)) {
    drain_commands();
    if (exit_) return;
    if (pending_.next_step() <= step) apply_due_changes();
  }
  if (target_ && step >= target_->step) {
    if (options_.batch) {
      end_batch_run();
      return;
    }
    reach_target();
  }
  if (const int signo = stop_signal(); signo != 0 || stop_requested_.load()) {
    stop_for_signal(signo);
    return;
  }
  if (options_.stop_after_s > 0 && (step & 63) == 0 &&
      std::chrono::duration<double>(Clock::now() - options_.started).count() >= options_.stop_after_s) {
    spdlog::warn("wall-time limit: stopping at step {} t={:.6g} after {}", step, world_.state().time,
                 format_duration(std::chrono::duration<double>(Clock::now() - options_.started).count()));
    journal({{"op", "shutdown"}, {"reason", "max-walltime"}});
    const bool saved = checkpoint_and_wait("max-walltime");
    supersede_target();
    finish(End::kWallTime, saved ? kExitTempFail : kExitCantCreate);
    if (saved) spdlog::info("exiting {} so the job can be resubmitted with --restart auto", kExitTempFail);
    return;
  }
  const double dt = world_.params().dt;
  const bool usr1 = take_checkpoint_request();
  const bool autosave_due = world_.state().time + 0.5 * dt >= next_autosave_;
  if (autosave_due) next_autosave_ = next_autosave_after(world_.state().time, dt, options_.autosave_every);
  if (usr1 || autosave_due) checkpoint_async(usr1 ? "SIGUSR1" : "autosave");
}

void SimRunner::end_batch_run() {
  const WorldState& s = world_.state();
  const double elapsed = std::chrono::duration<double>(Clock::now() - options_.started).count();
  spdlog::info("reached t={:.6g} at step {} with {} rods in {}", s.time, s.step, s.rods.size(),
               format_duration(elapsed));
  const bool saved = s.step == options_.resumed_at_step || writer_ == nullptr || checkpoint_and_wait("final");
  target_.reset();
  finish(End::kTarget, saved ? kExitOk : kExitCantCreate);
}

void SimRunner::stop_for_signal(int signo) {
  const char* why = stop_signal_name(signo);
  spdlog::info("{} at step {} t={:.6g}: writing a checkpoint, then exiting", why,
               world_.state().step, world_.state().time);
  bool saved = true;
  if (!stopped_) {
    journal({{"op", "shutdown"}, {"reason", why}});
    saved = checkpoint_and_wait(why);
  }
  supersede_target();
  finish(End::kStopSignal, saved ? kExitOk : kExitCantCreate);
  const WorldState& s = world_.state();
  if (saved) {
    spdlog::info("stopped at step {} t={:.6g} with {} rods after {}; state hash {}; resume with "
                 "--restart auto", s.step, s.time, s.rods.size(),
                 format_duration(std::chrono::duration<double>(Clock::now() - options_.started).count()),
                 hash_hex(world_.state_hash()));
  }
}

void SimRunner::drain_commands() {
  std::deque<std::pair<Command, Completion>> batch;
  {
    std::lock_guard lock(queue_mutex_);
    batch.swap(queue_);
    has_commands_.store(false, std::memory_order_release);
  }
  for (auto& [command, done] : batch) {
    if (exit_) {
      reply(done, make_error(ErrorCode::kShuttingDown, "the server is shutting down"));
      continue;
    }
    try {
      execute(command, done);
    } catch (const std::exception& err) {
      spdlog::error("internal error applying a command: {}", err.what());
      reply(done, make_error(ErrorCode::kInternalError, std::string("internal error: ") + err.what()));
    }
  }
  publish(false);
}

void SimRunner::apply_due_changes() {
  for (PendingChange& c : pending_.take_due(world_.state().step)) {
    if (auto err = apply_change(c.name, c.value, c.source, c.id, nullptr, c.text)) {
      spdlog::error("step {}: scheduled change #{} {} = {} refused: {}", world_.state().step, c.id,
                    c.name, format_param_value(c.value), err->message);
      journal({{"op", "rejected"}, {"id", c.id}, {"name", c.name},
               {"value", param_value_json(c.value)}, {"reason", err->message}});
      if (options_.batch) {
        finish(End::kRefusedChange, kExitConfig);
        return;
      }
    }
  }
  publish(false);
}

std::optional<RpcError> SimRunner::apply_change(const std::string& name, const ParamValue& value,
                                                const std::string& source, std::int64_t id,
                                                Json* previous, const std::string& text) {
  if (auto err = check_param_change(world_.params(), name, value, "")) return err;
  Params next = world_.params();
  const ParamValue before = get_param(next, name);
  const std::string advice_before = time_step_advice(next);
  set_param(next, name, value);
  const double old_dt = world_.params().dt;
  try {
    world_.set_params(next);
  } catch (const ParamError& err) {
    return make_error(ErrorCode::kOutOfRange, err.what(), {{"field", "value"}});
  }
  const WorldState& s = world_.state();
  if (world_.params().dt != old_dt) {
    pending_.resolve_times_again(s.step, s.time, world_.params().dt);
    if (target_ && !target_->by_step) {
      target_->step = s.step + steps_between(s.time, target_->time, world_.params().dt);
    }
  }
  const ParamValue after = get_param(world_.params(), name);
  Json entry = {{"op", "set"}, {"name", name}, {"value", param_value_json(after)},
                {"previous", param_value_json(before)}, {"source", source}};
  if (id > 0) entry["id"] = id;
  if (!text.empty()) entry["text"] = text;
  journal(std::move(entry));
  spdlog::info("step {} t={:.6g}: {} = {} (was {}){}", s.step, s.time, name, param_value_json(after).dump(),
               param_value_json(before).dump(), id > 0 ? fmt::format(", change #{}", id) : std::string());
  // A change that leaves dt too coarse for the contacts is applied (the user may mean it), and
  // said in the log before its symptom, an overlap at the bound, can show.
  if (const std::string advice = time_step_advice(world_.params()); !advice.empty() && advice != advice_before) {
    spdlog::warn("after {} = {}: {}", name, param_value_json(after).dump(), advice);
  }
  if (previous != nullptr) *previous = param_value_json(before);
  return std::nullopt;
}

void SimRunner::reach_target() {
  mode_ = Mode::kPaused;
  Target t = std::move(*target_);
  target_.reset();
  spdlog::info("paused at step {} t={:.6g} (target t={:.6g})", world_.state().step,
               world_.state().time, t.time);
  if (t.waiter) {
    reply(t.waiter, stamp({{"state", "paused"}, {"completed", true}, {"from_step", t.from_step},
                    {"from_time", t.from_time}, {"target_time", t.time}}));
  }
  publish(false);
}

void SimRunner::supersede_target() {
  if (!target_) return;
  Target t = std::move(*target_);
  target_.reset();
  if (t.waiter) {
    reply(t.waiter, stamp({{"state", state_name()}, {"completed", false}, {"from_step", t.from_step},
                    {"from_time", t.from_time}, {"target_time", t.time}}));
  }
}

// ---- Commands ----------------------------------------------------------------------------------

void SimRunner::execute(Command& c, Completion& done) {
  using K = Command::Kind;
  const bool allowed_when_stopped =
      c.kind == K::kScheduleList || (c.kind == K::kShutdown && !c.checkpoint);
  if (stopped_ && !allowed_when_stopped) {
    reply(done, stopped_error(stop_reason_));
    return;
  }
  switch (c.kind) {
    case K::kSet: cmd_set(c, done); return;
    case K::kPause:
    case K::kResume: {
      const bool pause = c.kind == K::kPause;
      const char* previous = state_name();
      mode_ = pause ? Mode::kPaused : Mode::kRunning;
      supersede_target();
      journal({{"op", pause ? "pause" : "resume"}});
      reply(done, stamp({{"state", pause ? "paused" : "running"}, {"previous_state", previous}}));
      return;
    }
    case K::kAdvance: {
      const double target = world_.state().time + c.duration;
      if (!std::isfinite(target) || c.duration / world_.params().dt > 1e15) {
        reply(done, make_error(ErrorCode::kOutOfRange,
                        "duration " + format_param_value(c.duration) +
                            " is too large for the simulation clock; send a shorter duration",
                        {{"field", "duration"}, {"value", c.duration}}));
        return;
      }
      cmd_run_to(target, c.wait, "advance", done);
      return;
    }
    case K::kRunUntil: {
      const WorldState& s = world_.state();
      if (!(c.until / world_.params().dt < 1e15) || steps_between(s.time, c.until, world_.params().dt) < 1) {
        reply(done, make_error(ErrorCode::kOutOfRange,
                        "time " + format_param_value(c.until) +
                            " is not in the future: the simulation is at time " +
                            format_param_value(s.time) +
                            "; send a later time, or use advance with a duration",
                        {{"field", "time"}, {"value", c.until}, {"allowed", {{"exclusiveMinimum", s.time}}}}));
        return;
      }
      cmd_run_to(c.until, c.wait, "run_until", done);
      return;
    }
    case K::kCheckpoint: cmd_checkpoint(done); return;
    case K::kScheduleAdd: cmd_schedule_add(c, done); return;
    case K::kScheduleList:
      reply(done, stamp({{"action", "list"}, {"added", 0}, {"removed", 0}, {"pending", pending_.to_json()}}));
      return;
    case K::kScheduleClear: {
      const std::size_t removed = pending_.clear();
      journal({{"op", "schedule_clear"}, {"removed", removed}});
      reply(done, stamp({{"action", "clear"}, {"added", 0}, {"removed", removed}, {"pending", Json::array()}}));
      return;
    }
    case K::kShutdown: cmd_shutdown(c, done); return;
  }
}

std::optional<RpcError> SimRunner::resolve(const TimedSet& item, const std::string& prefix,
                                           std::int64_t& at) {
  const WorldState& s = world_.state();
  const double dt = world_.params().dt;
  if (item.at_step) {
    at = *item.at_step;
    if (at < s.step) {
      return make_error(ErrorCode::kScheduleConflict,
                        prefix + "at_step " + std::to_string(at) +
                            " is in the past (the simulation is at step " + std::to_string(s.step) +
                            "); nothing was queued",
                        {{"field", prefix + "at_step"}, {"value", at}});
    }
  } else {
    const double t = *item.at_time;
    if (t + 0.5 * dt < s.time) {
      return make_error(ErrorCode::kScheduleConflict,
                        prefix + "at_time " + format_param_value(t) +
                            " is in the past (the simulation is at time " + format_param_value(s.time) +
                            "); nothing was queued",
                        {{"field", prefix + "at_time"}, {"value", t}});
    }
    if (!((t - s.time) / dt < 1e15)) {
      return make_error(ErrorCode::kOutOfRange,
                        prefix + "at_time " + format_param_value(t) + " is too far in the future",
                        {{"field", prefix + "at_time"}, {"value", t}});
    }
    at = PendingChanges::boundary_for_time(s.step, s.time, dt, t);
  }
  if (pending_.has(item.name, at)) {
    return make_error(ErrorCode::kScheduleConflict,
                      prefix + "\"" + item.name + "\" already has a change queued for step " +
                          std::to_string(at) + "; clear it (schedule clear) or choose another step",
                      {{"field", prefix + (item.at_step ? "at_step" : "at_time")}});
  }
  return std::nullopt;
}

void SimRunner::cmd_set(Command& c, Completion& done) {
  const TimedSet& item = c.items.at(0);
  const WorldState& s = world_.state();
  if (!item.at_step && !item.at_time) {
    Json previous;
    if (auto err = apply_change(item.name, item.value, "set", 0, &previous)) {
      reply(done, std::move(*err));
      return;
    }
    reply(done, stamp({{"name", item.name}, {"previous", previous},
                {"value", param_value_json(get_param(world_.params(), item.name))},
                {"pending", false}, {"applied_at_step", s.step}, {"applied_at_time", s.time}}));
    return;
  }
  if (auto err = check_param_change(world_.params(), item.name, item.value, "")) {
    reply(done, std::move(*err));
    return;
  }
  std::int64_t at = 0;
  if (auto err = resolve(item, "", at)) {
    reply(done, std::move(*err));
    return;
  }
  if (pending_.size() >= PendingChanges::kMaxPending) {
    reply(done, make_error(ErrorCode::kOutOfRange, "too many pending changes; clear some (schedule clear)",
                           {{"field", "at_step"}}));
    return;
  }
  PendingChange change{0, item.name, item.value, at, item.at_time, "set", ""};
  const std::int64_t id = pending_.add(change);
  change.id = id;
  Json queued = PendingChanges::item_json(change);
  queued["step"] = at;  // the exact boundary it will apply at
  journal({{"op", "schedule_add"}, {"source", "set"}, {"items", Json::array({queued})}});
  reply(done, stamp({{"name", item.name}, {"previous", param_value_json(get_param(world_.params(), item.name))},
              {"value", param_value_json(item.value)}, {"pending", true},
              {"applied_at_step", at}, {"applied_at_time", time_of_boundary(at)}}));
}

void SimRunner::cmd_run_to(double target_time, bool wait, const char* op, Completion& done) {
  const WorldState& s = world_.state();
  supersede_target();
  const std::int64_t steps = steps_between(s.time, target_time, world_.params().dt);
  journal({{"op", op}, {"target_time", target_time}});
  Json result = {{"from_step", s.step}, {"from_time", s.time}, {"target_time", target_time}};
  if (steps <= 0) {  // shorter than half a step: the target is this boundary
    mode_ = Mode::kPaused;
    result["state"] = "paused";
    result["completed"] = true;
    reply(done, stamp(std::move(result)));
    return;
  }
  mode_ = Mode::kRunning;
  target_ = Target{s.step + steps, target_time, s.step, s.time, {}, false};
  if (wait) {
    target_->waiter = std::move(done);
  } else {
    result["state"] = "running";
    result["completed"] = false;
    reply(done, stamp(std::move(result)));
  }
}

void SimRunner::cmd_checkpoint(Completion& done) {
  if (writer_ == nullptr) {
    reply(done, make_error(ErrorCode::kCheckpointFailed, "this rodd has no data directory to write checkpoints to"));
    return;
  }
  checkpoint_async("request", [done](const CheckpointResult& r) {
    if (!r.ok) {
      done(make_error(ErrorCode::kCheckpointFailed,
                      "checkpoint failed: " + r.error + "; older checkpoints are intact and the run "
                      "goes on; free space or fix the permissions and retry"));
      return;
    }
    done(Json{{"path", r.path}, {"checksum", r.checksum}, {"bytes", r.bytes}, {"step", r.step},
              {"time", r.time}});
  });
}

void SimRunner::cmd_schedule_add(Command& c, Completion& done) {
  if (pending_.size() + c.items.size() > PendingChanges::kMaxPending) {
    reply(done, make_error(ErrorCode::kOutOfRange,
                           std::to_string(pending_.size()) + " changes are pending; at most " +
                               std::to_string(PendingChanges::kMaxPending) +
                               " may be; clear some (schedule clear) or add fewer",
                           {{"field", "items"}}));
    return;
  }
  std::vector<PendingChange> accepted;
  std::set<std::pair<std::int64_t, std::string>> batch;  // (step, name) of the accepted items
  for (std::size_t k = 0; k < c.items.size(); ++k) {
    const TimedSet& item = c.items[k];
    const std::string prefix = "items[" + std::to_string(k) + "].";
    auto refuse = [&](RpcError err) {
      err.message = "items[" + std::to_string(k) + "]: " + err.message +
                    (err.message.ends_with("nothing was queued") ? "" : "; nothing was added");
      reply(done, std::move(err));
    };
    if (auto err = check_param_change(world_.params(), item.name, item.value, prefix)) {
      refuse(std::move(*err));
      return;
    }
    std::int64_t at = 0;
    if (auto err = resolve(item, prefix, at)) {
      refuse(std::move(*err));
      return;
    }
    if (!batch.insert({at, item.name}).second) {
      refuse(make_error(ErrorCode::kScheduleConflict,
                        "two changes of \"" + item.name + "\" fall on step " + std::to_string(at) +
                            " (an earlier item and this one)",
                        {{"field", prefix + (item.at_step ? "at_step" : "at_time")}}));
      return;
    }
    accepted.push_back({0, item.name, item.value, at, item.at_time, "schedule", ""});
  }
  Json items = Json::array();
  for (PendingChange& a : accepted) {
    a.id = pending_.add(a);
    Json item = PendingChanges::item_json(a);
    item["step"] = a.at_step;  // the exact boundary it will apply at
    items.push_back(std::move(item));
  }
  journal({{"op", "schedule_add"}, {"source", "schedule"}, {"items", items}});
  reply(done, stamp({{"action", "add"}, {"added", accepted.size()}, {"removed", 0}, {"pending", pending_.to_json()}}));
}

void SimRunner::cmd_shutdown(Command& c, Completion& done) {
  std::string path;
  if (c.checkpoint) {
    if (writer_ == nullptr) {
      reply(done, make_error(ErrorCode::kCheckpointFailed,
                      "this rodd has no data directory to checkpoint to; send shutdown with "
                      "\"checkpoint\": false"));
      return;
    }
    journal({{"op", "shutdown"}, {"reason", "request"}});
    double copy_ms = 0.0;
    Checkpoint ckpt = make_checkpoint_now(&copy_ms);
    const CheckpointResult r = writer_->write_now(std::move(ckpt), "shutdown", copy_ms);
    if (!r.ok) {
      journal({{"op", "shutdown_failed"}, {"reason", r.error}});
      reply(done, make_error(ErrorCode::kCheckpointFailed,
                      "shutdown refused: the checkpoint failed (" + r.error + "); the server keeps "
                      "running; free space, or send shutdown with \"checkpoint\": false"));
      return;
    }
    path = r.path;
  } else {
    journal({{"op", "shutdown"}, {"reason", "request, no checkpoint"}});
  }
  supersede_target();
  spdlog::info("shutdown at step {} t={:.6g}{}", world_.state().step, world_.state().time,
               path.empty() ? std::string(" without a checkpoint") : "; checkpoint " + path);
  reply(done, stamp({{"checkpoint", path.empty() ? Json(nullptr) : Json(path)}}));
  finish(End::kShutdown, kExitOk);
}

Checkpoint SimRunner::make_checkpoint_now(double* copy_ms) {
  const auto t0 = Clock::now();
  Checkpoint ckpt = writer_ != nullptr ? writer_->recycled() : Checkpoint{};
  ckpt.params = world_.params();
  ckpt.state = world_.state();  // the copy: the only time the run waits for a checkpoint
  ckpt.extensions.clear();
  *copy_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  DaemonState d;
  d.pending = pending_;
  d.set_options = set_options_;
  if (!options_.batch) {
    d.paused = mode_ == Mode::kPaused;
    if (target_) d.target_time = target_->time;
  }
  if (journal_ != nullptr) {
    journal_->sync();
    d.journal_bytes = journal_->bytes();
    d.journal_entries = journal_->entries();
  }
  ckpt.extensions[kDaemonStateExtension] = d.encode();
  if (sample_) ckpt.extensions[kDaemonSampleExtension] = sample_to_json(*sample_).dump();
  if (journal_ != nullptr) ckpt.extensions[kDaemonJournalExtension] = journal_->text();
  if (extensions_) {
    try {
      extensions_(ckpt.extensions);
    } catch (const std::exception& err) {
      if (options_.batch) throw HookFailure(err.what());
      // The checkpoint is still worth writing: days of compute matter more than the record.
      spdlog::error("checkpoint at step {}: {}; the checkpoint is written without it", ckpt.state.step,
                    err.what());
    }
  }
  return ckpt;
}

void SimRunner::checkpoint_async(const char* reason, CheckpointWriter::Done done) {
  if (writer_ == nullptr) {
    spdlog::warn("no --data-dir: {} checkpoint at step {} skipped", reason, world_.state().step);
    return;
  }
  double copy_ms = 0.0;
  Checkpoint ckpt = make_checkpoint_now(&copy_ms);
  writer_->submit(std::move(ckpt), reason, std::move(done), copy_ms);
}

bool SimRunner::checkpoint_and_wait(const char* reason) {
  if (writer_ == nullptr) {
    spdlog::warn("no --data-dir: {} checkpoint at step {} skipped", reason, world_.state().step);
    return true;
  }
  double copy_ms = 0.0;
  Checkpoint ckpt = make_checkpoint_now(&copy_ms);
  return writer_->write_now(std::move(ckpt), reason, copy_ms).ok;
}

// ---- Snapshots and progress --------------------------------------------------------------------

void SimRunner::publish(bool is_sample) {
  const auto now = Clock::now();
  const std::int64_t rod_steps = world_.timings().rod_steps;
  const double since = std::chrono::duration<double>(now - rate_since_).count();
  if (mode_ != Mode::kRunning || stopped_) {
    rate_ = 0.0;
    rate_since_ = now;
    rate_rod_steps_ = rod_steps;
  } else if (since >= 0.25) {
    rate_ = static_cast<double>(rod_steps - rate_rod_steps_) / since;
    rate_since_ = now;
    rate_rod_steps_ = rod_steps;
  }
  if (is_sample) sample_ = std::make_shared<const Observables>(world_.observables());
  auto snap = std::make_shared<Snapshot>();
  const WorldState& s = world_.state();
  snap->step = s.step;
  snap->time = s.time;
  snap->state = state_name();
  snap->stop_reason = stop_reason_;
  snap->state_hash = hash_hex(world_.state_hash());
  snap->n_rods = static_cast<std::int64_t>(s.rods.size());
  snap->rod_steps_per_s = rate_;
  snap->params = world_.params();
  snap->sample = sample_;
  snap->is_sample = is_sample;
  std::shared_ptr<const Snapshot> published = std::move(snap);
  {
    std::lock_guard lock(snapshot_mutex_);
    snapshot_ = published;
  }
  last_publish_ = now;
  // Replies go out after the snapshot they describe is visible: a client that sends `status`
  // right after a `set` reply sees the new value.
  std::vector<std::pair<Completion, Outcome>> replies;
  replies.swap(replies_);
  for (auto& [done, outcome] : replies) done(std::move(outcome));
  if (publish_listener_) publish_listener_(published);
}

void SimRunner::reply(Completion& done, Outcome outcome) {
  if (done) replies_.emplace_back(std::move(done), std::move(outcome));
  done = nullptr;
}

void SimRunner::log_progress() {
  const auto now = Clock::now();
  if (std::chrono::duration<double>(now - last_progress_).count() < options_.progress_every_s) return;
  last_progress_ = now;
  const WorldState& s = world_.state();
  const Observables* o = sample_.get();
  std::string target;
  if (target_) {
    const double eta = eta_seconds(s.time, target_->time, world_.params().dt, s.rods.size(), rate_);
    target = fmt::format(" target t={:g} ETA {}", target_->time, format_duration(eta));
  }
  spdlog::info("t={:.3f} step={} N={} mu={:g} Q={:.3f} Nc={:g} <Px>={:.4g} <Pz>={:.4g} rod-steps/s={:.3g} "
               "pending={}{}", s.time, s.step, s.rods.size(), world_.params().mu, o ? o->Q : 0.0,
               o ? o->n_columns : 0.0, o ? o->pressure_x : 0.0, o ? o->pressure_z : 0.0, rate_,
               pending_.size(), target);
}

}  // namespace rods::server
