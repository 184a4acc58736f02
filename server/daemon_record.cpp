#include "daemon_record.hpp"

#include <spdlog/spdlog.h>

#include "record_segment.hpp"

namespace rods::server {

DaemonRecord::DaemonRecord(std::unique_ptr<Recorder> first, std::string data_dir, double flush_every_s,
                           double retry_every_s)
    : recorder_(std::move(first)),
      data_dir_(std::move(data_dir)),
      flush_every_s_(flush_every_s),
      retry_every_s_(retry_every_s) {}

void DaemonRecord::suspend(const RecorderError& err) {
  ++failures_;
  recording_ = false;
  failed_at_step_ = last_step_;
  last_try_ = std::chrono::steady_clock::now();
  recorder_->abandon();
  spdlog::error("{}; recording suspended (the run goes on): {} is left as it is, and a new segment "
                "is tried every {:g} s", err.what(), recorder_->path(), retry_every_s_);
}

void DaemonRecord::try_resume(const World& world) {
  if ((world.state().step & 63) != 0) return;  // the clock is read rarely
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_try_).count() < retry_every_s_) return;
  last_try_ = now;
  try {
    recorder_ = open_record_segment(data_dir_, "", flush_every_s_, world, recorder_->cursor());
  } catch (const RecorderError& err) {
    spdlog::warn("recording still suspended: {}", err.what());
    return;
  }
  recording_ = true;
  spdlog::warn("recording resumed in {} at step {}; the rows of steps {} to {} are not recorded",
               recorder_->path(), world.state().step, failed_at_step_, world.state().step);
}

void DaemonRecord::after_step(const World& world) {
  if (!recording_) {
    try_resume(world);
    return;
  }
  last_step_ = world.state().step;
  try {
    recorder_->after_step(world);
  } catch (const RecorderError& err) {
    suspend(err);
  }
}

void DaemonRecord::record_command(std::int64_t step, double time, std::string_view text) {
  if (recording_) recorder_->record_command(step, time, text);
}

std::string DaemonRecord::flush_for_checkpoint() {
  if (recording_) {
    try {
      recorder_->flush(/*durable=*/true);  // every row the checkpoint covers is on disk first
    } catch (const RecorderError& err) {
      suspend(err);
    }
  }
  return recorder_->cursor();
}

void DaemonRecord::close() {
  if (!recording_) return;  // abandoned: nothing more to write
  try {
    recorder_->close();
  } catch (const RecorderError& err) {
    spdlog::error("closing the record: {} (the checkpoint is what a restart needs)", err.what());
  }
}

}  // namespace rods::server
