#include "camera/control_protocol.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>

#include "base/clock.hpp"
#include "base/posix.hpp"

namespace rangesift::camera {
namespace {

bool is_token(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (std::isspace(static_cast<unsigned char>(c)) || !std::isprint(static_cast<unsigned char>(c))) return false;
  return true;
}

}  // namespace

Result<std::string> format_set_request(std::string_view camera, std::string_view parameter, double value) {
  if (!is_token(camera))
    return fail(Errc::invalid_argument, "camera name \"" + std::string(camera) + "\" is empty or has spaces");
  if (!is_token(parameter))
    return fail(Errc::invalid_argument, "parameter \"" + std::string(parameter) + "\" is empty or has spaces");
  if (!std::isfinite(value))
    return fail(Errc::invalid_argument, "value for " + std::string(parameter) + " is not finite");
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);  // shortest round-trip form
  if (ec != std::errc()) return fail(Errc::internal, "cannot format value");
  return "set " + std::string(camera) + " " + std::string(parameter) + " " + std::string(buf, end) + "\n";
}

Result<std::string> format_get_request(std::string_view camera, std::string_view parameter) {
  auto set = format_set_request(camera, parameter, 0);
  if (!set) return set;
  return "get " + std::string(camera) + " " + std::string(parameter) + "\n";
}

Result<SetRequest> parse_set_request(std::string_view line) {
  auto next = [&line]() {
    while (!line.empty() && line.front() == ' ') line.remove_prefix(1);
    const auto sp = line.find(' ');
    std::string_view tok = line.substr(0, sp);
    line.remove_prefix(sp == std::string_view::npos ? line.size() : sp);
    return tok;
  };
  const std::string original(line);
  if (next() != "set") return fail(Errc::bad_input, "request \"" + original + "\" does not start with \"set\"");
  SetRequest r;
  r.camera = next();
  r.parameter = next();
  const auto v = next();
  while (!line.empty() && line.front() == ' ') line.remove_prefix(1);
  if (r.camera.empty() || r.parameter.empty() || v.empty() || !line.empty())
    return fail(Errc::bad_input, "request \"" + original + "\": usage: set <camera> <parameter> <value>");
  auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), r.value);
  if (ec != std::errc() || p != v.data() + v.size() || !std::isfinite(r.value))
    return fail(Errc::bad_input, "request \"" + original + "\": value \"" + std::string(v) + "\" is not a number");
  return r;
}

Result<std::string> control_request(const std::string& socket_path, std::string_view request, int timeout_ms) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (socket_path.size() >= sizeof addr.sun_path)
    return fail(Errc::invalid_argument, "control socket path too long: " + socket_path);
  std::memcpy(addr.sun_path, socket_path.c_str(), socket_path.size() + 1);
  auto fd = posix_call("socket(AF_UNIX)", [] { return ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0); });
  if (!fd) return std::unexpected(fd.error());
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{*fd};
  if (auto c = posix_call("connect(" + socket_path + ") (is rangesiftd running?)",
                          [&] { return ::connect(*fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr); });
      !c)
    return std::unexpected(c.error());
  std::size_t sent = 0;
  while (sent < request.size()) {
    auto n = posix_call("write(" + socket_path + ")",
                        [&] { return ::send(*fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL); });
    if (!n) return std::unexpected(n.error());
    sent += static_cast<std::size_t>(*n);
  }
  std::string reply;
  const Nanos deadline = monotonic_ns() + ms_to_ns(timeout_ms);
  char buf[512];
  for (;;) {
    const Nanos left = deadline - monotonic_ns();
    if (left <= 0)
      return fail(Errc::timeout, "no reply from " + socket_path + " within " + std::to_string(timeout_ms) + " ms");
    pollfd p{*fd, POLLIN, 0};
    auto r =
        posix_call("poll(" + socket_path + ")", [&] { return ::poll(&p, 1, static_cast<int>(left / 1'000'000) + 1); });
    if (!r) return std::unexpected(r.error());
    if (*r == 0) continue;
    auto n = posix_call("read(" + socket_path + ")", [&] { return ::recv(*fd, buf, sizeof buf, 0); });
    if (!n) return std::unexpected(n.error());
    if (*n == 0) break;  // the daemon closed: the reply is complete
    reply.append(buf, static_cast<std::size_t>(*n));
  }
  return reply;
}

}  // namespace rangesift::camera
