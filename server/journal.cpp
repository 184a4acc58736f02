#include "journal.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace rods::server {

namespace fs = std::filesystem;
using proto::Json;

namespace {

std::int64_t count_entries(const std::string& text) {
  std::int64_t n = 0;
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t nl = text.find('\n', at);
    if (nl == std::string::npos) nl = text.size();
    if (nl > at) ++n;
    at = nl + 1;
  }
  return n;
}

}  // namespace

Journal::Journal(std::string path) : path_(std::move(path)) {
  {
    std::ifstream in(path_, std::ios::binary);
    text_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  open_append();
  bytes_ = text_.size();
  entries_ = count_entries(text_);
}

Journal::~Journal() {
  if (file_ != nullptr) std::fclose(file_);
}

void Journal::open_append() {
  file_ = std::fopen(path_.c_str(), "ae");
  if (file_ == nullptr) {
    throw std::runtime_error("cannot open the command journal '" + path_ + "': " + std::strerror(errno));
  }
}

std::string Journal::continue_from(const std::string& prefix, const std::string& suffix) {
  if (text_.starts_with(prefix)) return truncate_to(prefix.size(), count_entries(prefix), suffix);
  std::fclose(file_);
  file_ = nullptr;
  const std::string aside = path_ + ".discarded-" + suffix;
  const bool had_text = !text_.empty();
  if (had_text) {
    std::ofstream out(aside, std::ios::binary | std::ios::app);
    out << text_;
    if (!out) throw std::runtime_error("cannot write '" + aside + "'");
  }
  {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out << prefix;
    if (!out) throw std::runtime_error("cannot restore the journal '" + path_ + "'");
  }
  text_ = prefix;
  bytes_ = prefix.size();
  entries_ = count_entries(prefix);
  open_append();
  return had_text ? aside : "";
}

std::string Journal::truncate_to(std::uint64_t bytes, std::int64_t entries, const std::string& suffix) {
  if (bytes >= bytes_) return "";
  std::fclose(file_);
  file_ = nullptr;
  const std::string tail = text_.substr(static_cast<std::size_t>(bytes));
  const std::string aside = path_ + ".discarded-" + suffix;
  {
    std::ofstream out(aside, std::ios::binary | std::ios::app);
    out << tail;
    if (!out) throw std::runtime_error("cannot write '" + aside + "'");
  }
  std::error_code ec;
  fs::resize_file(path_, bytes, ec);
  if (ec) throw std::runtime_error("cannot truncate the journal '" + path_ + "': " + ec.message());
  bytes_ = bytes;
  entries_ = entries;
  text_.resize(static_cast<std::size_t>(bytes));
  open_append();
  return aside;
}

void Journal::append(Json entry) {
  entries_ += 1;
  // seq, step, time and op first: the keys a reader looks for, and every entry has them.
  nlohmann::ordered_json line;
  line["seq"] = entries_;
  for (const char* key : {"step", "time", "op"}) {
    if (entry.contains(key)) line[key] = entry[key];
  }
  for (auto& [key, value] : entry.items()) {
    if (key != "step" && key != "time" && key != "op") line[key] = value;
  }
  const std::string text = line.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size() || std::fflush(file_) != 0) {
    throw std::runtime_error("cannot append to the command journal '" + path_ + "': " +
                             std::strerror(errno));
  }
  bytes_ += text.size();
  text_ += text;
}

void Journal::sync() {
  if (file_ != nullptr) ::fdatasync(::fileno(file_));
}

std::vector<Json> read_journal(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the journal '" + path + "'");
  std::vector<Json> out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    try {
      out.push_back(Json::parse(line));
    } catch (const Json::exception& err) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": not a journal entry (" +
                               err.what() + ")");
    }
    if (!out.back().is_object() || !out.back().contains("op") || !out.back().contains("step")) {
      throw std::runtime_error(path + ":" + std::to_string(number) +
                               ": a journal entry needs \"op\" and \"step\"");
    }
  }
  return out;
}

}  // namespace rods::server
