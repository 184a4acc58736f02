#include "data_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "exit_codes.hpp"

namespace rods::server {
namespace fs = std::filesystem;
namespace {

std::string create_dir(const std::string& path) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec || !fs::is_directory(path)) {
    throw DataDirError(kExitCantCreate, "cannot create data directory '" + path + "': " +
                                            (ec ? ec.message() : "exists and is not a directory"));
  }
  return path;
}

CheckpointStore open_store(const std::string& dir, int keep) {
  try {
    return CheckpointStore(dir + "/checkpoints", keep);
  } catch (const CheckpointWriteError& err) {
    throw DataDirError(kExitCantCreate, err.what());
  }
}

}  // namespace

DataDir::DataDir(std::string path, int keep_checkpoints)
    : path_(create_dir(path)), store_(open_store(path_, keep_checkpoints)) {
  const std::string lock_path = path_ + "/rodd.lock";
  lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) {
    throw DataDirError(kExitCantCreate,
                       "cannot create '" + lock_path + "': " + std::strerror(errno));
  }
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    std::ifstream in(lock_path);
    std::string pid;
    std::getline(in, pid);
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw DataDirError(kExitTempFail, "data directory '" + path_ + "' is in use by another rodd" +
                                          (pid.empty() ? "" : " (pid " + pid + ")") +
                                          "; stop it first or choose another --data-dir");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(lock_fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t w = ::write(lock_fd_, pid.data(), pid.size());
  }
  store_.remove_temporaries();
}

DataDir::~DataDir() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

bool DataDir::holds_run() const {
  std::error_code ec;
  return fs::exists(run_params_path(), ec) || !store_.list().empty();
}

std::optional<Params> DataDir::run_params() const {
  std::error_code ec;
  if (!fs::exists(run_params_path(), ec)) return std::nullopt;
  return params_from_toml_file(run_params_path());
}

void DataDir::write_run_params(const Params& params, const std::string& comment) {
  std::string text;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) text += "# " + line + "\n";
  text += params_to_toml(params);
  try {
    write_file_atomically(run_params_path(), text);
  } catch (const CheckpointWriteError& err) {
    throw DataDirError(kExitCantCreate, err.what());
  }
}

}  // namespace rods::server
