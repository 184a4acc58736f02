// The daemon's record through a full disk (issue 14 item 6): on a write failure it stops writing
// into its segment, retries a new segment now and then, and resumes there once writes succeed.
// A full disk is RLIMIT_FSIZE in a child process: writes of that process alone fail (EFBIG).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "../support/temp_dir.hpp"
#include "../support/test_world.hpp"
#include "daemon_record.hpp"
#include "record_segment.hpp"

namespace rods::server {
namespace {

namespace fs = std::filesystem;

using testing::small_channel;

// Steps until `done` or `limit` of wall time; false on the time limit.
template <typename Done>
bool step_until(World& world, DaemonRecord& record, Done done, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    world.step();
    record.after_step(world);
  }
  return true;
}

// The child's checks; the exit code names the first that failed (0: all passed).
int outage(const std::string& dir) {
  World world(small_channel());
  DaemonRecord record(open_record_segment(dir, "", /*flush_every_s=*/0.0, world, ""), dir, 0.0,
                      /*retry_every_s=*/0.3);
  const auto steps = [&](int n) { return [&world, target = world.state().step + n] { return world.state().step >= target; }; };
  if (!step_until(world, record, steps(2000), std::chrono::seconds(60)) || record.failures() != 0) return 1;

  // The disk is full: the first failed write suspends the record...
  std::signal(SIGXFSZ, SIG_IGN);
  rlimit limit{};
  ::getrlimit(RLIMIT_FSIZE, &limit);
  const rlimit full{1, limit.rlim_max};
  ::setrlimit(RLIMIT_FSIZE, &full);
  if (!step_until(world, record, [&] { return record.failures() == 1; }, std::chrono::seconds(60))) return 2;
  if (record.recording()) return 3;
  const auto size = fs::file_size(dir + "/run-0000.h5");
  // ... and while it lasts nothing more is written and nothing fails again (retries only try).
  const auto outage_end = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  step_until(world, record, [&] { return std::chrono::steady_clock::now() > outage_end; }, std::chrono::seconds(5));
  if (record.failures() != 1 || record.recording()) return 4;
  if (fs::file_size(dir + "/run-0000.h5") != size) return 5;
  if (record.flush_for_checkpoint().empty()) return 6;  // a checkpoint still gets the cursor

  // Space again: a new segment opens and recording goes on there.
  ::setrlimit(RLIMIT_FSIZE, &limit);
  if (!step_until(world, record, [&] { return record.recording(); }, std::chrono::seconds(30))) return 7;
  if (record.segment() != 1) return 8;
  if (!step_until(world, record, steps(2000), std::chrono::seconds(60)) || record.failures() != 1) return 9;
  record.close();
  if (recorder_segments(dir).size() != 2) return 10;
  return 0;
}

TEST(DaemonRecord, StopsWritingWhileWritesFailAndResumesInANewSegment) {
  testing::TempDir dir;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) ::_exit(outage(dir.path()));
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "the child died of signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0) << "check " << WEXITSTATUS(status) << " of outage() failed";
}

}  // namespace
}  // namespace rods::server
