// The recorder: a run's output as HDF5 files following H5MD 1.1 (DESIGN.md "Files a run
// writes"), fed by whoever drives the World (the batch runner, the daemon's simulation thread)
// after each step. It never runs inside World::step: it reads the state, the latest
// observables, the per-rod virial and the step's events, buffers rows, and writes them as
// blocks.
//
// One file per segment: <dir>/run-<k, 4 digits>.h5 is created at each start or restart. Rows
// of a segment started from a state at step S have steps > S. A restart from a checkpoint at
// step S starts a new segment after S; rows of earlier segments beyond S (written after that
// checkpoint, by the process that was killed) are superseded. The Python reader
// (analysis/rods_analysis/reader.py) presents all segments as one run: for each segment it
// keeps the rows with step ≤ the start step of every later segment.
//
// Crash safety: the files are written in SWMR mode (readable while they grow, never corrupted
// by SIGKILL), and `flush(true)` before each checkpoint makes every row up to the checkpoint's
// step durable, so no row a checkpoint covers can be lost. A killed writer leaves its file
// marked "open for writing"; SWMR readers open it anyway, and the next segment's recorder
// clears the mark so that any reader can. A segment is set up as .run-<k>.h5.tmp and appears
// under its name only once it is in SWMR mode, so a kill during set-up leaves no unreadable
// run-<k>.h5. An earlier segment too damaged to open is moved to <dir>/damaged/ (set_aside()).
//
// Layout of a segment (shapes: T rows in time, N rods per frame, padded):
//
//   /h5md                 version = [1, 1]; author/name; creator/name, creator/version (build id)
//   /segment              attributes index, start_step, start_time, started (UTC), restart_from
//   /parameters/<name>    every parameter at the segment's start, scalar, with unit, live,
//                         description; attribute `toml`: the resolved configuration
//   /observables/<name>/{step, time, value}   every sample (Δt_s): n_rods, exits_low,
//                         exits_high, divisions, mu, mean_length, packing_fraction, Q,
//                         director_angle, nematic_xx, nematic_xz, sigma_{paper,love}_{xx,zz,xz,zx},
//                         pressure_x, pressure_z, wall_force_low, wall_force_high, max_overlap,
//                         n_columns, n_columns_q1, n_columns_q3; value shape (T); `unit` on value
//   /observables/stress_grid_{xx,zz,xz}/...   every field_interval: paper stress per cell,
//                         value (T, nz, nx); cell centres in stress_grid_x (nx), stress_grid_z (nz)
//   /observables/velocity_profile_{vz,vx,count}/...  value (T, bins); bin centres in
//                         velocity_profile_z (bins)
//   /particles/rods/      every snapshot_interval: id, parent_id (T, N) int64 fill −1 (live rods
//                         first, ascending id); position, orientation u, velocity (T, N, 2) in
//                         (x, z); length, growth_rate, division_length, birth_time,
//                         angular_velocity (T, N); virial (T, N, 2, 2); fill NaN; box/
//   /lineage/             one row per rod that left: id, parent_id, birth_time, death_time,
//                         death_step, fate (enum divided | exited_low | exited_high)
//   /journal/{step, time, value}   accepted commands (one JSON line each, ≤ 1023 bytes)
//
// Shared step and time datasets are hard links (H5MD §"time-dependent data").
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "rods/world.hpp"

namespace rods {

// Writing the record failed (disk full, permission, a damaged file). The message names the
// file and the reason.
class RecorderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RecorderOptions {
  std::string dir;                    // the data directory (must exist)
  // A block is written when this many rows are buffered, or when `flush_every_s` wall seconds
  // have passed since the last one (checked at samples), so live readers lag by about that.
  std::size_t block_samples = 500;    // observable samples (50 time units at Δt_s = 0.1)
  std::size_t block_snapshots = 8;    // rod snapshots
  std::size_t block_fields = 50;      // stress grids / velocity profiles
  double flush_every_s = 10.0;        // [s]
  std::string author;                 // h5md/author/name; empty: $USER
  std::string restart_from;           // the checkpoint the run resumed from ("" for a fresh run)
};

// The checkpoint extension key under which the recorder's cursor travels.
inline constexpr const char* kRecorderExtension = "recorder.cursor";

// The segment files of `dir` (run-<k>.h5), in segment order.
std::vector<std::string> recorder_segments(const std::string& dir);

class Recorder {
 public:
  // Starts a new segment for the run at `world`'s current step boundary. `cursor` is the text
  // `cursor()` returned when the checkpoint the world came from was taken ("" for a fresh run
  // or a checkpoint without one: the cadences are then taken up from the state's time).
  // Throws RecorderError.
  Recorder(RecorderOptions options, const World& world, std::string_view cursor = {});
  ~Recorder();  // close(), swallowing errors: call close() to see them
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Call after every World::step. Cheap unless the step sampled or a rod left.
  void after_step(const World& world);
  // One accepted command (a JSON line) that took effect at this step boundary.
  void record_command(std::int64_t step, double time, std::string_view text);
  // Writes every buffered row; with `durable`, also fsyncs the file. Call flush(true) before
  // a checkpoint is written. Throws RecorderError.
  void flush(bool durable = false);
  // flush(true), then close the file (it is then marked complete). Throws RecorderError.
  void close();

  // The state to store in a checkpoint (extension kRecorderExtension): the next snapshot and
  // field times, so a restart takes them exactly where the checkpoint left them.
  std::string cursor() const;

  const std::string& path() const;
  int segment() const;
  // Earlier segments found marked "open for writing" (left by a killed writer) and cleared.
  const std::vector<std::string>& recovered() const;
  // Earlier segments that do not open at all (truncated, overwritten), moved to DIR/damaged/ so
  // that readers skip them; the run goes on in a new segment and loses only their rows.
  struct SetAside {
    std::string path, moved_to, why;
  };
  const std::vector<SetAside>& set_aside() const;

  struct Stats {
    std::int64_t samples = 0, snapshots = 0, fields = 0, lineage_rows = 0, commands = 0;
    std::int64_t blocks = 0;
    double seconds = 0.0;             // wall time spent in the recorder [s]
  };
  const Stats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rods
