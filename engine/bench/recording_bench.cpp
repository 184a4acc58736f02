#include "recording_bench.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "rods/recorder.hpp"

void report_recording_cost(rods::World& world, std::int64_t steps) {
  using clock = std::chrono::steady_clock;
  const char* base = std::getenv("TMPDIR");
  std::string dir = std::string(base != nullptr ? base : "/tmp") + "/rods-bench-record-XXXXXX";
  if (::mkdtemp(dir.data()) == nullptr) {
    std::printf("recording: cannot create a temporary directory; skipped\n");
    return;
  }
  rods::Params p = world.params();
  p.threads = 1;  // the recorder runs on the simulation thread: compare with one force thread
  world.set_params(p);
  std::printf("recording: the standard scenario, %lld more steps on 1 thread with the HDF5 recorder "
              "at the default cadences (samples every %g, snapshots every %g, fields every %g)\n",
              static_cast<long long>(steps), p.sample_interval, p.snapshot_interval, p.field_interval);
  {
    rods::RecorderOptions options;
    options.dir = dir;
    rods::Recorder recorder(options, world);
    const auto t0 = clock::now();
    for (std::int64_t k = 0; k < steps; ++k) {
      world.step();
      recorder.after_step(world);
    }
    recorder.flush(false);  // the block the run would write a little later
    const double wall = std::chrono::duration<double>(clock::now() - t0).count();
    const rods::Recorder::Stats s = recorder.stats();
    const auto d0 = clock::now();
    recorder.flush(true);
    const double durable_ms = std::chrono::duration<double, std::milli>(clock::now() - d0).count();
    const double bytes = static_cast<double>(std::filesystem::file_size(recorder.path()));
    std::printf("  %lld samples, %lld snapshots, %lld fields, %lld lineage rows in %lld blocks: "
                "%.1f ms in the recorder of %.2f s stepping = %.2f%% of the step time\n",
                static_cast<long long>(s.samples), static_cast<long long>(s.snapshots),
                static_cast<long long>(s.fields), static_cast<long long>(s.lineage_rows),
                static_cast<long long>(s.blocks), 1e3 * s.seconds, wall,
                100.0 * s.seconds / (wall - s.seconds));
    std::printf("  file %.0f KiB (%.0f KiB per time unit); a durable flush (before each "
                "checkpoint) took %.1f ms more\n", bytes / 1024.0,
                bytes / 1024.0 / (static_cast<double>(steps) * p.dt), durable_ms);
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}
