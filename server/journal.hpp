// The command journal: every accepted mutation, one JSON object per line, stamped with the step
// and time of the boundary where it took effect (DESIGN.md "The daemon"). It lives beside the
// checkpoints (DIR/journal.jsonl); a checkpoint records how much of it belongs to its state
// (bytes and entries), and a restart from that checkpoint sets the rest aside, so the journal
// always tells the history of the state the run continues from.
//
//   {"seq":7,"step":1500,"time":0.3,"op":"set","name":"mu","value":0.45,"previous":0.1,"source":"set"}
//
// ops: start, restart, set (a change that took effect: the only op replay applies), schedule_add,
// schedule_clear, rejected (a queued change refused when it came due), pause, resume, advance,
// run_until, shutdown. Checkpoints carry the journal up to their step (extension
// "daemon.journal"), so a restart restores it even when the file was lost.
// Seed + config (run.toml) + the `set` entries replay the run exactly:
// `rodd --batch --replay DIR/journal.jsonl --config DIR/run.toml`.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "rods/proto/json.hpp"

namespace rods::server {

class Journal {
 public:
  // Opens `path` for appending (creating it). Throws std::runtime_error naming the file.
  explicit Journal(std::string path);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  // Keeps the first `bytes` (`entries` lines) and moves anything after them to
  // `<path>.discarded-<suffix>` (the journal of a branch of the run that a restart abandoned).
  // Returns the path the tail went to, or "" when there was none.
  std::string truncate_to(std::uint64_t bytes, std::int64_t entries, const std::string& suffix);

  // Continues the journal of a checkpoint whose journal (up to its position) was `prefix`: the
  // file keeps `prefix` and anything after it is set aside as above; a file that does not begin
  // with `prefix` (lost, replaced, from another run) is set aside whole and `prefix` restored.
  std::string continue_from(const std::string& prefix, const std::string& suffix);

  // Appends one entry (`seq` is added) and flushes it to the kernel.
  void append(proto::Json entry);
  // fdatasync: called before a checkpoint records the journal's position.
  void sync();

  const std::string& path() const { return path_; }
  std::uint64_t bytes() const { return bytes_; }
  // Everything written so far (checkpoints carry it: extension "daemon.journal").
  const std::string& text() const { return text_; }
  std::int64_t entries() const { return entries_; }

 private:
  void open_append();
  std::string path_;
  std::FILE* file_ = nullptr;
  std::string text_;
  std::uint64_t bytes_ = 0;
  std::int64_t entries_ = 0;
};

// Every entry of a journal file, in order. Throws std::runtime_error naming the file and line.
std::vector<proto::Json> read_journal(const std::string& path);

}  // namespace rods::server
