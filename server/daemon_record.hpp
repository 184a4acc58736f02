// The daemon's HDF5 record, which must neither stop the run nor keep failing (issue 14 item 6).
// On the first write error its segment is abandoned: nothing more is written into it, so a full
// disk does not see it grow. Every `retry_every_s` wall seconds a new segment is tried from the
// step then; once one opens, recording resumes there. Readers stitch segments, so the record
// only lacks the rows from the failure to the resumption, and the log says which.
//
// (`rodd --batch` stops at a recording failure instead, exit 73, so that a restart gives a
// seamless record; see engine/RECORDING.md.)
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "rods/recorder.hpp"
#include "rods/world.hpp"

namespace rods::server {

class DaemonRecord {
 public:
  DaemonRecord(std::unique_ptr<Recorder> first, std::string data_dir, double flush_every_s,
               double retry_every_s = 30.0);

  // The recorder's hooks; while suspended they drop what they get (and after_step retries).
  void after_step(const World& world);
  void record_command(std::int64_t step, double time, std::string_view text);
  // Makes every recorded row durable before a checkpoint; returns the cursor to store in it.
  std::string flush_for_checkpoint();
  // Closes the segment. A failure is logged, never thrown: the checkpoint, not the record,
  // decides how rodd exits.
  void close();

  bool recording() const { return recording_; }
  int failures() const { return failures_; }      // write failures so far (each suspends)
  int segment() const { return recorder_->segment(); }

 private:
  void suspend(const RecorderError& err);
  void try_resume(const World& world);

  std::unique_ptr<Recorder> recorder_;  // abandoned while suspended (its cursor still holds)
  std::string data_dir_;
  double flush_every_s_;
  double retry_every_s_;
  bool recording_ = true;
  int failures_ = 0;
  std::int64_t last_step_ = 0;       // of the last step handed to the recorder
  std::int64_t failed_at_step_ = 0;
  std::chrono::steady_clock::time_point last_try_;
};

}  // namespace rods::server
