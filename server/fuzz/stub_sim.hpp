// A stand-in for the simulation thread: a fixed snapshot (with one observables sample) and
// commands completed at once with results shaped like the real ones. It lets the request
// handler be driven without a World: by the fuzz target and the handler tests.
#pragma once

#include <cmath>
#include <memory>

#include "rods/proto/error.hpp"
#include "sim_control.hpp"

namespace rods::server {

class StubSim final : public SimControl {
 public:
  StubSim() {
    auto s = std::make_shared<Snapshot>();
    s->step = 1000;
    s->time = 0.2;
    s->state = "running";
    s->state_hash = "0123456789abcdef";
    s->n_rods = 3;
    auto o = std::make_shared<Observables>();
    o->step = 1000;
    o->time = 0.2;
    o->mu = s->params.mu;
    o->n_rods = 3;
    o->Q = 0.5;
    o->grid_nx = 2;
    o->grid_nz = 1;
    o->field_xx = o->field_zz = o->field_xz = {0.0, 1.0};
    o->field_count = {1, 2};
    o->column_z = {-1.0, 0.0, 1.0};
    o->column_counts = {1, 2, 1};
    o->profile_z = {-1.0, 1.0};
    o->profile_vz = {-0.5, 0.0};
    o->profile_vx = {0.0, 0.0};
    o->profile_count = {2, 0};
    s->sample = o;
    s->is_sample = true;
    snapshot_ = s;
  }

  std::shared_ptr<const Snapshot> snapshot() const override { return snapshot_; }

  void submit(Command c, Completion done) override {
    submitted += 1;
    const auto& s = *snapshot_;
    auto stamp = [&](Json j) {
      j["step"] = s.step;
      j["time"] = s.time;
      return j;
    };
    using K = Command::Kind;
    switch (c.kind) {
      case K::kSet:
        done(stamp({{"name", c.items.at(0).name}, {"previous", 0.1}, {"value", 0.2}, {"pending", false},
                    {"applied_at_step", s.step}, {"applied_at_time", s.time}}));
        return;
      case K::kPause:
        done(stamp({{"state", "paused"}, {"previous_state", "running"}}));
        return;
      case K::kResume:
        done(stamp({{"state", "running"}, {"previous_state", "running"}}));
        return;
      case K::kAdvance:
      case K::kRunUntil:
        done(stamp({{"state", "paused"}, {"completed", true}, {"from_step", s.step}, {"from_time", s.time},
                    {"target_time", std::isfinite(c.until) ? c.until : 0.0}}));
        return;
      case K::kCheckpoint:
        done(proto::make_error(proto::ErrorCode::kCheckpointFailed, "the stub writes no checkpoints"));
        return;
      case K::kScheduleAdd:
      case K::kScheduleList:
      case K::kScheduleClear: {
        const char* action = c.kind == K::kScheduleAdd ? "add" : c.kind == K::kScheduleList ? "list" : "clear";
        done(stamp({{"action", action}, {"added", c.items.size()}, {"removed", 0}, {"pending", Json::array()}}));
        return;
      }
      case K::kShutdown:
        done(stamp({{"checkpoint", nullptr}}));
        return;
    }
  }

  int submitted = 0;

 private:
  std::shared_ptr<const Snapshot> snapshot_;
};

}  // namespace rods::server
