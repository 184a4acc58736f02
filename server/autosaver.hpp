// Writes checkpoints on a thread of its own, so the simulation stops only for the copy of the
// state taken at the step boundary, never for serialization or disk I/O.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "rods/checkpoint.hpp"

namespace rods::server {

class Autosaver {
 public:
  explicit Autosaver(CheckpointStore& store);
  ~Autosaver();  // finishes the write in flight
  Autosaver(const Autosaver&) = delete;
  Autosaver& operator=(const Autosaver&) = delete;

  // An object to copy the next checkpoint into: the one written last, so that copying the state
  // reuses its memory (a fresh 6 MB for 50 000 rods costs more in page faults than the copy).
  Checkpoint recycled();
  // Hands a checkpoint (already a copy) to the writer. If the previous one is still being
  // written, waits for it first: checkpoints are written in order, one at a time.
  // `copy_ms` is how long the run stopped to copy it (for the log line).
  void submit(Checkpoint checkpoint, std::string reason, double copy_ms = 0.0);
  // Waits until nothing is in flight. Returns whether the last write succeeded.
  bool wait_idle();

  struct Stats {
    int written = 0;
    int failed = 0;
    std::string last_path;    // the newest checkpoint written
    std::string last_error;   // of the latest failed write
    bool last_ok = true;
  };
  Stats stats();

 private:
  void run();

  CheckpointStore& store_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<Checkpoint> job_;
  std::optional<Checkpoint> spare_;
  std::string job_reason_;
  double job_copy_ms_ = 0.0;
  bool busy_ = false;
  bool quit_ = false;
  Stats stats_;
  std::thread thread_;
};

}  // namespace rods::server
