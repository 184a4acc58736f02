#include "endpoint.hpp"
#include "rods/build_id.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "rods/durable_file.hpp"
#include "rods/proto/json.hpp"
#include "rods/proto/limits.hpp"

namespace rods::server {

namespace {

void write_atomically(const std::string& path, const std::string& text) {
  try {
    write_file_atomically(path, text);
  } catch (const DurableWriteError& err) {
    throw std::runtime_error(err.what());
  }
}

}  // namespace

std::array<std::string, 2> endpoint_file_paths(const std::string& data_dir) {
  // endpoint.json first: whoever waits for rodd.endpoint then finds both.
  return {data_dir + "/endpoint.json", data_dir + "/rodd.endpoint"};
}

std::string write_endpoint_files(const std::string& data_dir, const Endpoint& e) {
  proto::Json j = {{"host", e.host},
                         {"port", e.port},
                         {"pid", static_cast<long>(::getpid())},
                         {"protocol_version", proto::kProtocolVersion},
                         {"build", std::string(rods::build_id())},
                         {"auth", e.auth}};
  if (e.http_port >= 0) j["http_port"] = e.http_port;  // the browser view (browser_view.hpp)
  const std::string text = j.dump() + "\n";
  const auto paths = endpoint_file_paths(data_dir);
  for (const std::string& path : paths) write_atomically(path, text);
  return paths.back();
}

void remove_endpoint_files(const std::string& data_dir) {
  std::error_code ec;
  for (const std::string& path : endpoint_file_paths(data_dir)) std::filesystem::remove(path, ec);
}

std::string create_token_file(const std::string& data_dir) {
  unsigned char raw[16];
  const int fd = ::open("/dev/urandom", O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::read(fd, raw, sizeof raw) != static_cast<ssize_t>(sizeof raw)) {
    if (fd >= 0) ::close(fd);
    throw std::runtime_error(std::string("cannot read /dev/urandom for a token: ") + std::strerror(errno));
  }
  ::close(fd);
  static const char* kHex = "0123456789abcdef";
  std::string token;
  for (unsigned char b : raw) {
    token += kHex[b >> 4];
    token += kHex[b & 15];
  }
  const std::string path = data_dir + "/token";
  try {
    write_file_atomically(path, token + "\n", {}, 0600);
  } catch (const DurableWriteError& err) {
    throw std::runtime_error("cannot write the token file '" + path + "': " + err.what());
  }
  return token;
}

bool notify_systemd(const std::string& state) {
  const char* socket_path = std::getenv("NOTIFY_SOCKET");
  if (socket_path == nullptr || socket_path[0] == '\0') return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::size_t len = std::strlen(socket_path);
  if (len >= sizeof addr.sun_path) return false;
  std::memcpy(addr.sun_path, socket_path, len);
  if (addr.sun_path[0] == '@') addr.sun_path[0] = '\0';  // abstract namespace
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  const auto addr_len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + len);
  const bool ok = ::sendto(fd, state.data(), state.size(), MSG_NOSIGNAL,
                           reinterpret_cast<const sockaddr*>(&addr), addr_len) >= 0;
  ::close(fd);
  return ok;
}

}  // namespace rods::server
