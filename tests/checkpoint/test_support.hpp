// Shared helpers of the checkpoint tests: small channels, temporary directories, files, and
// running the real rodd.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "../support/child_process.hpp"
#include "../support/temp_dir.hpp"
#include "../support/test_world.hpp"
#include "rods/params.hpp"

namespace rods::test {

using testing::small_channel;

using testing::read_file;
using testing::TempDir;
using testing::write_file;

// A child process running rodd with stdout and stderr in files.
using Child = testing::ChildProcess;

inline Child spawn_rodd(const std::vector<std::string>& args, const std::string& log_prefix) {
  std::vector<std::string> argv{RODD_PATH};
  argv.insert(argv.end(), args.begin(), args.end());
  return testing::spawn_logged(std::move(argv), log_prefix);
}

// The value of the last `state_hash=` line of a process's stdout, or "".
inline std::string hash_in(const std::string& out) {
  std::istringstream lines(out);
  std::string line, last;
  while (std::getline(lines, line)) {
    if (line.starts_with("state_hash=")) last = line.substr(11);
  }
  return last;
}

struct Result {
  int code = -1;
  std::string out, err;
  std::string hash() const { return hash_in(out); }
};

inline Result run_rodd(const std::vector<std::string>& args, const std::string& log_prefix) {
  Child child = spawn_rodd(args, log_prefix);
  Result r;
  r.code = child.wait();
  r.out = child.out();
  r.err = child.err();
  return r;
}

// Polls `done` every few milliseconds for at most `limit`.
template <class F>
bool wait_for(F done, std::chrono::milliseconds limit = std::chrono::milliseconds(20000)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return done();
}

}  // namespace rods::test
