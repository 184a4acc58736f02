// A directory of checkpoints: naming, the LATEST pointer, pruning to the newest K, loading the
// newest valid one with fallback, and clean-up after crashes (rods/checkpoint.hpp).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "rods/checkpoint.hpp"

namespace rods {
namespace fs = std::filesystem;
namespace {

constexpr std::string_view kPrefix = "ckpt-";
constexpr std::string_view kSuffix = ".rods";
constexpr const char* kLatest = "LATEST";

bool is_temporary(const std::string& name) {
  return name.size() > 5 && name.front() == '.' && name.ends_with(".tmp");
}

}  // namespace

std::string CheckpointStore::file_name(std::int64_t step) {
  char name[64];
  std::snprintf(name, sizeof(name), "ckpt-%012lld.rods", static_cast<long long>(step));
  return name;
}

std::int64_t CheckpointStore::step_of(std::string_view name) {
  if (!name.starts_with(kPrefix) || !name.ends_with(kSuffix)) return -1;
  const std::string_view digits = name.substr(kPrefix.size(), name.size() - kPrefix.size() - kSuffix.size());
  if (digits.empty() || digits.size() > 18) return -1;
  std::int64_t step = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return -1;
    step = step * 10 + (c - '0');
  }
  return step;
}

CheckpointStore::CheckpointStore(std::string dir, int keep) : dir_(std::move(dir)), keep_(std::max(keep, 1)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_)) {
    throw CheckpointWriteError("cannot create checkpoint directory '" + dir_ + "': " +
                               (ec ? ec.message() : "exists and is not a directory"));
  }
}

std::vector<std::string> CheckpointStore::list() const {
  std::vector<std::pair<std::int64_t, std::string>> found;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir_, ec)) {
    const std::string name = entry.path().filename().string();
    const std::int64_t step = step_of(name);
    if (step >= 0 && entry.is_regular_file(ec)) found.emplace_back(step, entry.path().string());
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::string> out;
  for (auto& f : found) out.push_back(std::move(f.second));
  return out;
}

std::string CheckpointStore::latest() const {
  std::ifstream in(dir_ + "/" + kLatest);
  std::string name;
  if (!in || !std::getline(in, name)) return "";
  if (step_of(name) < 0) return "";  // a pointer only ever names a checkpoint in this directory
  return dir_ + "/" + name;
}

std::string CheckpointStore::write(const Checkpoint& checkpoint, const CheckpointWriteHook& hook,
                                   std::size_t* bytes_written) {
  const std::int64_t step = checkpoint.state.step;
  const std::string name = file_name(step);
  const std::string path = dir_ + "/" + name;
  const std::size_t bytes = write_checkpoint(path, checkpoint, hook);
  if (bytes_written != nullptr) *bytes_written = bytes;
  write_file_atomically(dir_ + "/" + kLatest, name + "\n", hook);
  // Prune: keep this one and the keep − 1 newest older ones. Newer files (there should be none:
  // see set_aside_after) are left alone. A failed removal costs disk space, not safety.
  int kept = 0;
  for (const std::string& file : list()) {
    const std::int64_t s = step_of(fs::path(file).filename().string());
    if (s > step) continue;
    if (++kept > keep_) {
      std::error_code ec;
      fs::remove(file, ec);
    }
  }
  return path;
}

std::optional<CheckpointStore::Loaded> CheckpointStore::load_newest() const {
  // By step, newest first. LATEST lags the newest file by at most one interrupted write (a
  // crash between the checkpoint's rename and the pointer's), and a renamed checkpoint is
  // complete, so the step order is the one to trust.
  const std::vector<std::string> files = list();
  if (files.empty()) return std::nullopt;
  std::vector<CheckpointError> rejected;
  for (const std::string& file : files) {
    try {
      Loaded loaded;
      loaded.checkpoint = read_checkpoint(file, &loaded.info);
      loaded.path = file;
      loaded.rejected = std::move(rejected);
      return loaded;
    } catch (const CheckpointError& err) {
      rejected.push_back(err);
    }
  }
  std::string reasons;
  for (const CheckpointError& err : rejected) {
    if (!reasons.empty()) reasons += "; ";
    reasons += fs::path(err.source()).filename().string() + ": " + err.reason();
  }
  throw CheckpointError(rejected.front().kind(), dir_,
                        "none of the " + std::to_string(rejected.size()) +
                            " checkpoints is valid (" + reasons + ")");
}

int CheckpointStore::remove_temporaries() const {
  int removed = 0;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir_, ec)) {
    if (is_temporary(entry.path().filename().string())) {
      std::error_code rm;
      if (fs::remove(entry.path(), rm)) ++removed;
    }
  }
  return removed;
}

std::vector<std::string> CheckpointStore::set_aside_after(std::int64_t step,
                                                          const std::vector<std::string>& damaged) const {
  std::vector<std::string> moved;
  for (const std::string& file : list()) {
    const std::string name = fs::path(file).filename().string();
    if (step_of(name) <= step) continue;
    const bool bad = std::find(damaged.begin(), damaged.end(), file) != damaged.end();
    const fs::path target_dir = fs::path(dir_) / (bad ? "damaged" : "superseded");
    std::error_code ec;
    fs::create_directories(target_dir, ec);
    fs::path target = target_dir / name;
    for (int k = 1; fs::exists(target, ec); ++k) target = target_dir / (name + "." + std::to_string(k));
    fs::rename(file, target, ec);
    if (ec) {
      throw CheckpointWriteError("cannot move '" + file + "' aside to '" + target.string() +
                                 "': " + ec.message());
    }
    moved.push_back(target.string());
  }
  if (!moved.empty()) {  // the pointer names the newest checkpoint that is left
    const std::vector<std::string> left = list();
    std::error_code ec;
    if (left.empty()) fs::remove(fs::path(dir_) / kLatest, ec);
    else write_file_atomically(dir_ + "/" + kLatest, fs::path(left.front()).filename().string() + "\n");
  }
  return moved;
}

}  // namespace rods
