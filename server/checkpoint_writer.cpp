#include "checkpoint_writer.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>

#include "rods/world_state.hpp"

namespace rods::server {

std::string checkpoint_checksum(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char header[32] = {};
  in.read(reinterpret_cast<char*>(header), sizeof header);
  if (in.gcount() != sizeof header) return "";
  std::uint64_t xxh = 0;
  for (int k = 7; k >= 0; --k) xxh = (xxh << 8) | header[24 + k];  // little-endian u64
  return hash_hex(xxh);
}

CheckpointWriter::CheckpointWriter(CheckpointStore& store) : store_(store), thread_([this] { run(); }) {}

CheckpointWriter::~CheckpointWriter() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void CheckpointWriter::submit(Checkpoint checkpoint, std::string reason, Done done) {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [this] { return jobs_.size() < 2; });
  jobs_.push_back({std::move(checkpoint), std::move(reason), std::move(done)});
  lock.unlock();
  cv_.notify_all();
}

CheckpointResult CheckpointWriter::write_now(Checkpoint checkpoint, std::string reason) {
  std::promise<CheckpointResult> promise;
  auto future = promise.get_future();
  submit(std::move(checkpoint), std::move(reason),
         [&promise](const CheckpointResult& r) { promise.set_value(r); });
  return future.get();
}

CheckpointResult CheckpointWriter::write(const Job& job) {
  CheckpointResult r;
  r.step = job.checkpoint.state.step;
  r.time = job.checkpoint.state.time;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    std::size_t bytes = 0;
    r.path = std::filesystem::absolute(store_.write(job.checkpoint, {}, &bytes)).string();
    r.bytes = bytes;
    r.checksum = checkpoint_checksum(r.path);
    r.ok = true;
    spdlog::info("checkpoint ({}) at step {} t={:.6g}: {} ({} bytes, {} rods, {:.1f} ms)", job.reason,
                 r.step, r.time, r.path, r.bytes, job.checkpoint.state.rods.size(),
                 std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  } catch (const std::exception& err) {
    r.error = err.what();
    spdlog::error("checkpoint ({}) at step {} failed: {}; earlier checkpoints in {} stay valid",
                  job.reason, r.step, r.error, store_.dir());
  }
  return r;
}

void CheckpointWriter::run() {
  for (;;) {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [this] { return quit_ || !jobs_.empty(); });
    if (jobs_.empty()) return;
    Job job = std::move(jobs_.front());
    lock.unlock();
    const CheckpointResult result = write(job);
    if (job.done) job.done(result);
    lock.lock();
    jobs_.pop_front();
    lock.unlock();
    cv_.notify_all();
  }
}

}  // namespace rods::server
