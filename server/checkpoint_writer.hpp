// The daemon's checkpoint writer: a thread that writes checkpoints to the store in the order
// they were handed in and reports each result to a callback, so that a `checkpoint` request is
// answered when its file is durable while the simulation thread goes on stepping. (The batch
// runner's Autosaver has no completion callback; this is the same idea with one.)
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "rods/checkpoint.hpp"

namespace rods::server {

struct CheckpointResult {
  bool ok = false;
  std::string path;       // absolute
  std::string error;      // when !ok
  std::uint64_t bytes = 0;
  std::string checksum;   // payload XXH3 from the file header, 16 hex digits
  std::int64_t step = 0;
  double time = 0.0;
};

class CheckpointWriter {
 public:
  using Done = std::function<void(const CheckpointResult&)>;

  explicit CheckpointWriter(CheckpointStore& store);
  ~CheckpointWriter();  // finishes what is queued
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;

  // Queues a checkpoint (already a copy of the state); `done` runs on the writer thread. At most
  // two wait: a third submit waits for the oldest to be written.
  void submit(Checkpoint checkpoint, std::string reason, Done done = {});
  // Writes after everything queued and waits for the result.
  CheckpointResult write_now(Checkpoint checkpoint, std::string reason);

 private:
  struct Job {
    Checkpoint checkpoint;
    std::string reason;
    Done done;
  };
  void run();
  CheckpointResult write(const Job& job);

  CheckpointStore& store_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  bool quit_ = false;
  std::thread thread_;
};

// The payload checksum a checkpoint file's header records (checkpoint.hpp, offset 24), as hex.
std::string checkpoint_checksum(const std::string& path);

}  // namespace rods::server
