// The checkpoint envelope: magic, version, lengths, checksums and the checks of a load, in the
// order rods/checkpoint.hpp documents. The payload is checkpoint_payload.cpp's, the durable
// write durable_file.cpp's.
#include "rods/checkpoint.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "checkpoint_payload.hpp"
#include "rods/build_id.hpp"
#include "rods/world.hpp"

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

CheckpointError::CheckpointError(CheckpointErrorKind kind, std::string source, std::string reason)
    : std::runtime_error("checkpoint '" + source + "': " + reason),
      kind_(kind), source_(std::move(source)), reason_(std::move(reason)) {}

Checkpoint make_checkpoint(const World& world) {
  return Checkpoint{world.params(), world.state(), {}};
}

// ---- Encoding --------------------------------------------------------------------------------------

std::string checkpoint_bytes(const Checkpoint& checkpoint) {
  const std::string_view build_id = rods::build_id().substr(0, kMaxBuildId);
  const std::size_t header_bytes = kFixedHeader + build_id.size() + 8;

  std::string out;
  out.reserve(header_bytes + 1024 + checkpoint.state.rods.size() * 15 * 8 + 16 * 8);
  out.resize(header_bytes);
  checkpoint_detail::append_payload(out, checkpoint);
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
  if (!checkpoint_detail::looks_like_archive(payload)) {
    reject(K::kCorruptPayload, source,
           "payload does not decode: it does not start with a Boost binary archive header");
  }
  try {
    recorded_hash = checkpoint_detail::decode_payload(payload, ckpt);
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
