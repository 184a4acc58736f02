#include "autosaver.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

namespace rods::server {

Autosaver::Autosaver(CheckpointStore& store) : store_(store), thread_([this] { run(); }) {}

Autosaver::~Autosaver() {
  {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [this] { return !busy_; });
    quit_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void Autosaver::submit(Checkpoint checkpoint, std::string reason, double copy_ms) {
  std::unique_lock lock(mutex_);
  if (busy_) {
    const auto t0 = std::chrono::steady_clock::now();
    cv_.wait(lock, [this] { return !busy_; });
    spdlog::warn("waited {:.0f} ms for the previous checkpoint to finish writing",
                 std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  job_ = std::move(checkpoint);
  job_reason_ = std::move(reason);
  job_copy_ms_ = copy_ms;
  busy_ = true;
  lock.unlock();
  cv_.notify_all();
}

Checkpoint Autosaver::recycled() {
  std::lock_guard lock(mutex_);
  if (!spare_) return Checkpoint{};
  Checkpoint out = std::move(*spare_);
  spare_.reset();
  return out;
}

bool Autosaver::wait_idle() {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [this] { return !busy_; });
  return stats_.last_ok;
}

Autosaver::Stats Autosaver::stats() {
  std::lock_guard lock(mutex_);
  return stats_;
}

void Autosaver::run() {
  for (;;) {
    Checkpoint job;
    std::string reason;
    double copy_ms = 0.0;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [this] { return quit_ || job_.has_value(); });
      if (!job_.has_value()) return;
      job = std::move(*job_);
      job_.reset();
      reason = std::move(job_reason_);
      copy_ms = job_copy_ms_;
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::string path, error;
    std::size_t bytes = 0;
    try {
      path = store_.write(job, {}, &bytes);
    } catch (const std::exception& err) {
      error = err.what();
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    {
      std::lock_guard lock(mutex_);
      if (error.empty()) {
        stats_.written += 1;
        stats_.last_path = path;
        stats_.last_ok = true;
        spdlog::info("checkpoint ({}) at step {} t={:.6g}: {} ({} bytes, {} rods; the run paused "
                     "{:.2f} ms for the copy, the writer took {:.1f} ms)", reason, job.state.step,
                     job.state.time, path, bytes, job.state.rods.size(), copy_ms, ms);
      } else {
        stats_.failed += 1;
        stats_.last_error = error;
        stats_.last_ok = false;
        spdlog::error("checkpoint ({}) at step {} failed: {}; {}", reason, job.state.step, error,
                      stats_.last_path.empty() ? "earlier checkpoints in " + store_.dir() + " stay valid"
                                               : "the previous checkpoint " + stats_.last_path +
                                                     " stays valid");
      }
      busy_ = false;
      spare_ = std::move(job);
    }
    cv_.notify_all();
  }
}

}  // namespace rods::server
