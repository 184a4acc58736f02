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

#include "rods/params.hpp"

namespace rods::test {

// A 20 × 20 channel: it fills by t ≈ 3 (≈ 65 rods), then rods divide and leave every time unit,
// at ≈ 25 time units per wall second on one core.
inline Params small_channel() {
  Params p;
  p.Lx = 20.0;
  p.Lz = 20.0;
  return p;
}

class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base != nullptr ? base : "/tmp") + "/rods-ckpt-test-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

inline void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A child process running rodd with stdout and stderr in files.
struct Child {
  pid_t pid = -1;
  std::string out_path, err_path;

  std::string out() const { return read_file(out_path); }
  std::string err() const { return read_file(err_path); }
  // Exit code, or 128 + signal when it was killed.
  int wait() {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0) {
      if (errno != EINTR) throw std::runtime_error("waitpid failed");
    }
    pid = -1;
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
    return -1;
  }
  // True when the child has exited (and reaps it; `code` gets what wait() would return).
  bool exited(int& code) {
    int status = 0;
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == 0) return false;
    pid = -1;
    code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return true;
  }
  void signal(int signo) const { ::kill(pid, signo); }
};

inline Child spawn_rodd(const std::vector<std::string>& args, const std::string& log_prefix) {
  Child child;
  child.out_path = log_prefix + ".out";
  child.err_path = log_prefix + ".err";
  std::vector<std::string> argv_strings{RODD_PATH};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int out = ::open(child.out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(child.err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, 1);
    ::dup2(err, 2);
    // Threads that sleep rather than spin at OpenMP barriers: on a shared, oversubscribed test
    // machine spinning makes --threads 2 tens of times slower (results are the same either way).
    ::setenv("OMP_WAIT_POLICY", "passive", 0);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  child.pid = pid;
  return child;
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
