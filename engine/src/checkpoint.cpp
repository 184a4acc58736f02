// The checkpoint envelope, its Boost.Serialization payload and durable file writes
// (the layout is documented in rods/checkpoint.hpp).
#include "rods/checkpoint.hpp"

#include <boost/archive/archive_exception.hpp>
#include <boost/archive/binary_iarchive.hpp>
#include <boost/archive/binary_oarchive.hpp>
#include <boost/serialization/array_wrapper.hpp>
#include <boost/serialization/split_free.hpp>
#include <boost/serialization/tracking.hpp>
#include <boost/serialization/version.hpp>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <streambuf>
#include <system_error>
#include <tuple>
#include <type_traits>

#include "rods/world.hpp"

#ifndef RODS_BUILD_ID
#define RODS_BUILD_ID "unknown"
#endif

// ---- Boost.Serialization of the engine's types ---------------------------------------------------
//
// Class version 1 of each type is format version 1. A later format that changes a type bumps its
// BOOST_CLASS_VERSION and keeps reading the older versions here (`if (version >= 2) ar & ...`).
//
// Columns and texts are written as a u64 length and raw bytes, and every length read back is
// checked against the bytes the payload has left before anything is allocated: a payload that
// passed its checksum but was crafted (or written by a broken build) cannot ask for gigabytes.

namespace rods::checkpoint_detail {

// The payload being decoded on this thread (null while encoding).
inline thread_local std::streambuf* t_source = nullptr;

inline void require_bytes(std::uint64_t count, std::size_t item_bytes, const char* what) {
  if (t_source == nullptr) return;
  const auto left = static_cast<std::uint64_t>(t_source->in_avail());
  if (count > left / item_bytes) {
    throw std::length_error(std::string(what) + " of " + std::to_string(count) +
                            " items runs past the end of the payload (" + std::to_string(left) +
                            " bytes left)");
  }
}

template <class Archive, class T>
void save_column(Archive& ar, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  ar << n;
  if (n > 0) ar << boost::serialization::make_array(v.data(), v.size());
}

template <class Archive, class T>
void load_column(Archive& ar, std::vector<T>& v) {
  std::uint64_t n = 0;
  ar >> n;
  require_bytes(n, sizeof(T), "a rod column");
  v.resize(static_cast<std::size_t>(n));
  if (n > 0) ar >> boost::serialization::make_array(v.data(), v.size());
}

template <class Archive>
void save_text(Archive& ar, const std::string& s) {
  const std::uint64_t n = s.size();
  ar << n;
  if (n > 0) ar.save_binary(s.data(), s.size());
}

template <class Archive>
void load_text(Archive& ar, std::string& s) {
  std::uint64_t n = 0;
  ar >> n;
  require_bytes(n, 1, "a text");
  s.resize(static_cast<std::size_t>(n));
  if (n > 0) ar.load_binary(s.data(), s.size());
}

// The extensions map, as its own versioned type.
struct Extensions {
  std::map<std::string, std::string>* map;
};

}  // namespace rods::checkpoint_detail

namespace boost::serialization {

using rods::checkpoint_detail::load_text;
using rods::checkpoint_detail::save_text;

// Params go by name, from the parameter table, so a parameter added to the table is saved
// without touching this file, and an older checkpoint that lacks it loads with the value that
// keeps the behaviour of the build that wrote it (params_absent_from_older_files), not with
// today's default: a restart continues the model it was started with. Every value passes the
// table's range check on load.
template <class Archive>
void save(Archive& ar, const rods::Params& params, unsigned /*version*/) {
  const auto& specs = rods::param_specs();
  const auto count = static_cast<std::uint32_t>(specs.size());
  ar << count;
  for (const rods::ParamSpec& spec : specs) {
    const rods::ParamValue value = rods::get_param(params, spec.name);
    const auto tag = static_cast<std::uint8_t>(value.index());
    save_text(ar, std::string(spec.name));
    ar << tag;
    std::visit(
        [&ar](const auto& v) {
          if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>) save_text(ar, v);
          else ar << v;
        },
        value);
  }
}

template <class Archive>
void load(Archive& ar, rods::Params& params, unsigned /*version*/) {
  params = rods::params_absent_from_older_files();
  std::uint32_t count = 0;
  ar >> count;
  rods::checkpoint_detail::require_bytes(count, 10, "the parameter list");
  for (std::uint32_t k = 0; k < count; ++k) {
    std::string name;
    std::uint8_t tag = 0;
    load_text(ar, name);
    ar >> tag;
    rods::ParamValue value;
    switch (tag) {
      case 0: { bool v = false; ar >> v; value = v; break; }
      case 1: { std::int64_t v = 0; ar >> v; value = v; break; }
      case 2: { double v = 0; ar >> v; value = v; break; }
      case 3: { std::string v; load_text(ar, v); value = v; break; }
      default:
        throw std::runtime_error("parameter '" + name + "' has unknown value type " +
                                 std::to_string(tag));
    }
    rods::set_param(params, name, value);  // throws ParamError: unknown name, type, range
  }
}

// Version 1 has exactly these 15 columns, in RodStore::kColumns order. A new column is a new
// class version: bump BOOST_CLASS_VERSION(rods::RodStore) below and read version 1 without it.
static_assert(std::tuple_size_v<std::decay_t<decltype(rods::RodStore::kColumns)>> == 15,
              "RodStore columns changed: bump its checkpoint class version (checkpoint.cpp)");

template <class Archive>
void save(Archive& ar, const rods::RodStore& store, unsigned /*version*/) {
  const std::uint32_t columns = 15;
  ar << columns;
  store.for_each_column([&ar](const auto& column) { rods::checkpoint_detail::save_column(ar, column); });
}

template <class Archive>
void load(Archive& ar, rods::RodStore& store, unsigned /*version*/) {
  std::uint32_t columns = 0;
  ar >> columns;
  if (columns != 15) {
    throw std::runtime_error("the rod store has " + std::to_string(columns) +
                             " columns; version 1 has 15");
  }
  store.for_each_column([&ar](auto& column) { rods::checkpoint_detail::load_column(ar, column); });
}

template <class Archive>
void serialize(Archive& ar, rods::WorldState& s, unsigned /*version*/) {
  static_assert(sizeof(rods::WorldState) == sizeof(rods::RodStore) + 11 * 8,
                "WorldState changed: serialize the new field here and bump its class version");
  ar & s.rods;
  ar & s.step & s.time & s.time_origin_step & s.time_origin;
  ar & s.next_id & s.exits_low & s.exits_high & s.divisions & s.crossing_contacts;
  ar & s.sample_origin & s.next_sample_index;
}

template <class Archive>
void save(Archive& ar, const rods::checkpoint_detail::Extensions& ext, unsigned /*version*/) {
  const std::uint64_t n = ext.map->size();
  ar << n;
  for (const auto& [key, value] : *ext.map) {
    save_text(ar, key);
    save_text(ar, value);
  }
}

template <class Archive>
void load(Archive& ar, rods::checkpoint_detail::Extensions& ext, unsigned /*version*/) {
  std::uint64_t n = 0;
  ar >> n;
  rods::checkpoint_detail::require_bytes(n, 16, "the extension list");
  ext.map->clear();
  for (std::uint64_t k = 0; k < n; ++k) {
    std::string key, value;
    load_text(ar, key);
    load_text(ar, value);
    (*ext.map)[std::move(key)] = std::move(value);
  }
}

}  // namespace boost::serialization

BOOST_SERIALIZATION_SPLIT_FREE(rods::Params)
BOOST_SERIALIZATION_SPLIT_FREE(rods::RodStore)
BOOST_SERIALIZATION_SPLIT_FREE(rods::checkpoint_detail::Extensions)
BOOST_CLASS_VERSION(rods::Params, 1)
BOOST_CLASS_VERSION(rods::RodStore, 1)
BOOST_CLASS_VERSION(rods::WorldState, 1)
BOOST_CLASS_VERSION(rods::checkpoint_detail::Extensions, 1)
// Values, never shared through pointers: no object tracking (class versions are still stored).
BOOST_CLASS_TRACKING(rods::Params, boost::serialization::track_never)
BOOST_CLASS_TRACKING(rods::RodStore, boost::serialization::track_never)
BOOST_CLASS_TRACKING(rods::WorldState, boost::serialization::track_never)
BOOST_CLASS_TRACKING(rods::checkpoint_detail::Extensions, boost::serialization::track_never)

namespace rods {
namespace {

// Fixed header fields (rods/checkpoint.hpp): magic, version, header length, payload length,
// payload checksum, build id length; then the build id and the header checksum.
constexpr std::size_t kFixedHeader = 36;
constexpr std::size_t kMaxBuildId = 4096;

void put_u32(char* p, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) p[k] = static_cast<char>((v >> (8 * k)) & 0xffu);
}
void put_u64(char* p, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) p[k] = static_cast<char>((v >> (8 * k)) & 0xffu);
}
std::uint32_t get_u32(const char* p) {
  std::uint32_t v = 0;
  for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(p[k])) << (8 * k);
  return v;
}
std::uint64_t get_u64(const char* p) {
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(p[k])) << (8 * k);
  return v;
}

std::string hex64(std::uint64_t v) { return hash_hex(v); }

// Appends to a string: the archive writes straight behind the header, with no second copy.
class StringSink : public std::streambuf {
 public:
  explicit StringSink(std::string& out) : out_(out) {}

 protected:
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    out_.append(s, static_cast<std::size_t>(n));
    return n;
  }
  int_type overflow(int_type c) override {
    if (!traits_type::eq_int_type(c, traits_type::eof())) out_.push_back(traits_type::to_char_type(c));
    return traits_type::not_eof(c);
  }

 private:
  std::string& out_;
};

// Reads from a view of the file's bytes without copying them.
class ViewSource : public std::streambuf {
 public:
  explicit ViewSource(std::string_view bytes) {
    char* p = const_cast<char*>(bytes.data());  // the get area is only read
    setg(p, p, p + bytes.size());
  }
};

// The bytes every binary archive starts with: the length and text of Boost's signature
// "serialization::archive" (the library version after it differs between Boost versions).
const std::string& archive_signature() {
  static const std::string signature = [] {
    std::string bytes;
    StringSink sink(bytes);
    { boost::archive::binary_oarchive archive(sink); }
    return bytes.substr(0, 8 + 22);
  }();
  return signature;
}

std::string printable_prefix(std::string_view bytes) {
  std::string out;
  for (char c : bytes.substr(0, 8)) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f && c != '\\') {
      out += c;
    } else {
      static const char* digits = "0123456789abcdef";
      out += "\\x";
      out += digits[u >> 4];
      out += digits[u & 15u];
    }
  }
  return out;
}

[[noreturn]] void reject(CheckpointErrorKind kind, const std::string& source, std::string reason) {
  throw CheckpointError(kind, source, std::move(reason));
}

}  // namespace

const char* to_string(CheckpointErrorKind kind) {
  switch (kind) {
    case CheckpointErrorKind::kMissing: return "missing";
    case CheckpointErrorKind::kEmpty: return "empty";
    case CheckpointErrorKind::kWrongMagic: return "wrong magic";
    case CheckpointErrorKind::kTruncated: return "truncated";
    case CheckpointErrorKind::kCorruptHeader: return "corrupt header";
    case CheckpointErrorKind::kFutureVersion: return "future version";
    case CheckpointErrorKind::kCorruptPayload: return "corrupt payload";
    case CheckpointErrorKind::kInvalidContent: return "invalid content";
  }
  return "?";
}

const char* to_string(CheckpointWriteStage stage) {
  switch (stage) {
    case CheckpointWriteStage::kTempOpened: return "temp-opened";
    case CheckpointWriteStage::kHalfWritten: return "half-written";
    case CheckpointWriteStage::kWritten: return "written";
    case CheckpointWriteStage::kSynced: return "synced";
    case CheckpointWriteStage::kRenamed: return "renamed";
    case CheckpointWriteStage::kDirSynced: return "dir-synced";
  }
  return "?";
}

CheckpointError::CheckpointError(CheckpointErrorKind kind, std::string source, std::string reason)
    : std::runtime_error("checkpoint '" + source + "': " + reason),
      kind_(kind), source_(std::move(source)), reason_(std::move(reason)) {}

Checkpoint make_checkpoint(const World& world) {
  return Checkpoint{world.params(), world.state(), {}};
}

// ---- Encoding --------------------------------------------------------------------------------------

std::string checkpoint_bytes(const Checkpoint& checkpoint) {
  const std::string_view build_id = RODS_BUILD_ID;
  static_assert(sizeof(RODS_BUILD_ID) - 1 <= kMaxBuildId, "build id too long");
  const std::size_t header_bytes = kFixedHeader + build_id.size() + 8;

  std::string out;
  out.reserve(header_bytes + 1024 + checkpoint.state.rods.size() * 15 * 8 + 16 * 8);
  out.resize(header_bytes);
  {
    StringSink sink(out);
    boost::archive::binary_oarchive archive(sink);
    const std::uint64_t hash = state_hash(checkpoint.state);
    archive << checkpoint.params;
    archive << checkpoint.state;
    const checkpoint_detail::Extensions extensions{
        const_cast<std::map<std::string, std::string>*>(&checkpoint.extensions)};  // only read
    archive << extensions;
    archive << hash;
  }
  const std::size_t payload_bytes = out.size() - header_bytes;
  const std::uint64_t payload_xxh3 = XXH3_64bits(out.data() + header_bytes, payload_bytes);

  char* h = out.data();
  std::memcpy(h, kCheckpointMagic.data(), 8);
  put_u32(h + 8, kCheckpointFormatVersion);
  put_u32(h + 12, static_cast<std::uint32_t>(header_bytes));
  put_u64(h + 16, payload_bytes);
  put_u64(h + 24, payload_xxh3);
  put_u32(h + 32, static_cast<std::uint32_t>(build_id.size()));
  std::memcpy(h + kFixedHeader, build_id.data(), build_id.size());
  put_u64(h + header_bytes - 8, XXH3_64bits(h, header_bytes - 8));
  return out;
}

Checkpoint checkpoint_from_bytes(std::string_view bytes, const std::string& source,
                                 CheckpointInfo* info_out) {
  using K = CheckpointErrorKind;
  const std::size_t size = bytes.size();
  if (size == 0) reject(K::kEmpty, source, "empty file (0 bytes): an interrupted copy or a wrong path");

  // Magic: a shorter file that matches the magic so far is truncated, anything else is foreign.
  const std::size_t magic_seen = std::min<std::size_t>(size, 8);
  if (bytes.substr(0, magic_seen) != kCheckpointMagic.substr(0, magic_seen)) {
    reject(K::kWrongMagic, source,
           "not a rods checkpoint: it starts with \"" + printable_prefix(bytes) +
               "\" instead of the magic \"RODSCKPT\"");
  }
  if (size < 16) {
    reject(K::kTruncated, source,
           "truncated inside the header: " + std::to_string(size) + " bytes");
  }
  const char* h = bytes.data();
  const std::uint32_t version = get_u32(h + 8);
  const std::uint32_t header_bytes = get_u32(h + 12);
  if (header_bytes < kFixedHeader + 8 || header_bytes > kFixedHeader + kMaxBuildId + 8) {
    reject(K::kCorruptHeader, source,
           "corrupt header: impossible header length " + std::to_string(header_bytes));
  }
  if (size < header_bytes) {
    reject(K::kTruncated, source,
           "truncated inside the header: " + std::to_string(size) + " of " +
               std::to_string(header_bytes) + " header bytes");
  }
  const std::uint64_t header_sum = get_u64(h + header_bytes - 8);
  const std::uint64_t header_actual = XXH3_64bits(h, header_bytes - 8);
  if (header_sum != header_actual) {
    reject(K::kCorruptHeader, source,
           "corrupt header: header checksum mismatch (XXH3 " + hex64(header_actual) +
               ", recorded " + hex64(header_sum) + ")");
  }
  if (version == 0) reject(K::kCorruptHeader, source, "corrupt header: format version 0 does not exist");
  if (version > kCheckpointFormatVersion) {
    reject(K::kFutureVersion, source,
           "format version " + std::to_string(version) + " is newer than this build reads (up to " +
               std::to_string(kCheckpointFormatVersion) +
               "); resume it with the rodd that wrote it, or a newer one");
  }
  const std::uint64_t payload_bytes = get_u64(h + 16);
  const std::uint64_t payload_sum = get_u64(h + 24);
  const std::uint32_t build_id_bytes = get_u32(h + 32);
  if (kFixedHeader + build_id_bytes + 8 != header_bytes) {
    reject(K::kCorruptHeader, source, "corrupt header: build id length disagrees with header length");
  }
  const std::uint64_t available = size - header_bytes;
  if (available < payload_bytes) {
    reject(K::kTruncated, source,
           "truncated: the payload has " + std::to_string(available) + " of " +
               std::to_string(payload_bytes) + " bytes (file " + std::to_string(size) + " bytes)");
  }
  if (available > payload_bytes) {
    reject(K::kCorruptPayload, source,
           "corrupt: " + std::to_string(available - payload_bytes) +
               " unexpected bytes after the payload");
  }
  const std::string_view payload = bytes.substr(header_bytes);
  const std::uint64_t payload_actual = XXH3_64bits(payload.data(), payload.size());
  if (payload_actual != payload_sum) {
    reject(K::kCorruptPayload, source,
           "corrupt payload: payload checksum mismatch (XXH3 " + hex64(payload_actual) +
               ", recorded " + hex64(payload_sum) + ")");
  }

  // The bytes are what the writer wrote. Decode into a local value; only a fully checked
  // checkpoint leaves this function.
  Checkpoint ckpt;
  std::uint64_t recorded_hash = 0;
  if (!payload.starts_with(archive_signature())) {
    reject(K::kCorruptPayload, source,
           "payload does not decode: it does not start with a Boost binary archive header");
  }
  try {
    ViewSource src(payload);
    struct Guard {  // the length checks of the loaders read from this payload
      explicit Guard(std::streambuf* s) { checkpoint_detail::t_source = s; }
      ~Guard() { checkpoint_detail::t_source = nullptr; }
    } guard(&src);
    boost::archive::binary_iarchive archive(src);
    checkpoint_detail::Extensions extensions{&ckpt.extensions};
    archive >> ckpt.params;
    archive >> ckpt.state;
    archive >> extensions;
    archive >> recorded_hash;
    if (src.in_avail() != 0) {
      throw std::runtime_error(std::to_string(src.in_avail()) + " bytes left undecoded");
    }
  } catch (const ParamError& err) {
    reject(K::kInvalidContent, source, std::string("invalid parameters: ") + err.what());
  } catch (const std::exception& err) {
    reject(K::kCorruptPayload, source, std::string("payload does not decode: ") + err.what());
  }
  try {
    validate(ckpt.params);
  } catch (const ParamError& err) {
    reject(K::kInvalidContent, source, std::string("invalid parameters: ") + err.what());
  }
  const std::string problem = check_state(ckpt.state, ckpt.params.Lx);
  if (!problem.empty()) reject(K::kInvalidContent, source, "invalid state: " + problem);
  const std::uint64_t hash = state_hash(ckpt.state);
  if (hash != recorded_hash) {
    reject(K::kInvalidContent, source,
           "state hash " + hex64(hash) + " differs from the recorded " + hex64(recorded_hash));
  }

  if (info_out != nullptr) {
    CheckpointInfo& info = *info_out;
    info.format_version = version;
    info.build_id.assign(h + kFixedHeader, build_id_bytes);
    info.file_bytes = size;
    info.payload_bytes = payload_bytes;
    info.payload_xxh3 = payload_sum;
    info.state_hash = hash;
    info.step = ckpt.state.step;
    info.time = ckpt.state.time;
    info.rods = ckpt.state.rods.size();
  }
  return ckpt;
}

// ---- Files ---------------------------------------------------------------------------------------

namespace {

[[noreturn]] void write_failed(const std::string& what, const std::string& file, int err) {
  throw CheckpointWriteError("cannot write checkpoint: " + what + " '" + file +
                             "' failed: " + std::strerror(err));
}

void write_all(int fd, const char* data, std::size_t n, const std::string& file) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      write_failed("write to", file, errno);
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
}

std::pair<std::string, std::string> split_path(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return {".", path};
  return {slash == 0 ? "/" : path.substr(0, slash), path.substr(slash + 1)};
}

}  // namespace

namespace {

// The temporary file is always a new file of ours: whatever lies at its name (a stale temporary,
// or a symlink planted there to make us overwrite another file) is unlinked, never followed,
// and O_EXCL | O_NOFOLLOW refuse anything that appears there in between.
int create_temporary(const std::string& tmp, mode_t mode) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (::unlink(tmp.c_str()) != 0 && errno != ENOENT) write_failed("removal of stale", tmp, errno);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
    if (fd >= 0) {
      ::fchmod(fd, mode);  // exactly `mode`, whatever the umask
      return fd;
    }
    if (errno != EEXIST) write_failed("create", tmp, errno);
  }
  write_failed("create (something keeps appearing at its name)", tmp, EEXIST);
}

}  // namespace

void write_file_atomically(const std::string& path, std::string_view bytes,
                           const CheckpointWriteHook& hook, mode_t mode) {
  const auto [dir, name] = split_path(path);
  const std::string tmp = (dir == "/" ? "" : dir) + "/." + name + ".tmp";
  auto stage = [&](CheckpointWriteStage s) {
    if (hook) hook(s, path);
  };
  int fd = create_temporary(tmp, mode);
  bool renamed = false;
  auto cleanup = [&] {
    if (fd >= 0) ::close(fd);
    fd = -1;
    if (!renamed) ::unlink(tmp.c_str());
  };
  try {
    stage(CheckpointWriteStage::kTempOpened);
    const std::size_t half = bytes.size() / 2;
    write_all(fd, bytes.data(), half, tmp);
    stage(CheckpointWriteStage::kHalfWritten);
    write_all(fd, bytes.data() + half, bytes.size() - half, tmp);
    stage(CheckpointWriteStage::kWritten);
    if (::fsync(fd) != 0) write_failed("fsync of", tmp, errno);
    stage(CheckpointWriteStage::kSynced);
    const int closed = ::close(fd);
    fd = -1;
    if (closed != 0) write_failed("close of", tmp, errno);
    if (::rename(tmp.c_str(), path.c_str()) != 0) write_failed("rename to", path, errno);
    renamed = true;
    stage(CheckpointWriteStage::kRenamed);
    // The rename is durable only once the directory entry is.
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd < 0) write_failed("open of directory", dir, errno);
    const int synced = ::fsync(dfd);
    const int err = errno;
    ::close(dfd);
    if (synced != 0) write_failed("fsync of directory", dir, err);
    stage(CheckpointWriteStage::kDirSynced);
  } catch (const SimulatedCrash&) {
    if (fd >= 0) ::close(fd);  // a dying process's descriptors close; its files stay
    throw;
  } catch (const CheckpointWriteError&) {
    cleanup();
    throw;
  } catch (const std::exception& err) {
    cleanup();
    throw CheckpointWriteError("cannot write checkpoint '" + path + "': " + err.what());
  }
}

std::size_t write_checkpoint(const std::string& path, const Checkpoint& checkpoint,
                             const CheckpointWriteHook& hook) {
  const std::string bytes = checkpoint_bytes(checkpoint);
  write_file_atomically(path, bytes, hook);
  return bytes.size();
}

Checkpoint read_checkpoint(const std::string& path, CheckpointInfo* info) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw CheckpointError(CheckpointErrorKind::kMissing, path,
                          std::string("cannot open: ") + std::strerror(errno));
  }
  // Read straight into the buffer, sized from fstat and grown if the file is longer.
  std::string bytes;
  struct stat st {};
  std::size_t want = 1 << 16;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) want = static_cast<std::size_t>(st.st_size) + 1;
  std::size_t have = 0;
  for (;;) {
    if (bytes.size() < have + 1) bytes.resize(std::max(want, 2 * bytes.size()));
    const ssize_t r = ::read(fd, bytes.data() + have, bytes.size() - have);
    if (r < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw CheckpointError(CheckpointErrorKind::kMissing, path,
                            std::string("cannot read: ") + std::strerror(err));
    }
    if (r == 0) break;
    have += static_cast<std::size_t>(r);
  }
  bytes.resize(have);
  ::close(fd);
  return checkpoint_from_bytes(bytes, path, info);
}

}  // namespace rods
