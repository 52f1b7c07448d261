#include "daemon/status_server.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>

#include "base/log.hpp"
#include "base/posix.hpp"
#include "base/thread.hpp"

namespace rangesift::daemon {
namespace {

Result<sockaddr_un> address(const std::string& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof addr.sun_path) {
    return fail(Errc::invalid_argument, "daemon.status_socket \"" + path + "\": empty or longer than " +
                                            std::to_string(sizeof addr.sun_path - 1) + " characters");
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size());
  return addr;
}

}  // namespace

Result<std::unique_ptr<StatusServer>> StatusServer::open(const std::string& path, Handler handler) {
  auto addr = address(path);
  if (!addr) return std::unexpected(addr.error());
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  auto fd = posix_call("socket(AF_UNIX)", [] { return ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0); });
  if (!fd) return std::unexpected(fd.error());
  ::unlink(path.c_str());  // a stale socket of a previous run
  // umask covers the window between bind and chmod: nobody but owner/group can connect at any time.
  const mode_t old = ::umask(007);
  auto b = posix_call("bind(" + path + ")",
                      [&] { return ::bind(*fd, reinterpret_cast<const sockaddr*>(&*addr), sizeof *addr); });
  ::umask(old);
  if (!b) {
    ::close(*fd);
    return std::unexpected(b.error().context("daemon.status_socket"));
  }
  ::chmod(path.c_str(), 0660);
  auto l = posix_call("listen(" + path + ")", [&] { return ::listen(*fd, 8); });
  if (!l) {
    ::close(*fd);
    return std::unexpected(l.error());
  }
  return std::unique_ptr<StatusServer>(new StatusServer(path, *fd, std::move(handler)));
}

StatusServer::StatusServer(std::string path, int fd, Handler handler)
    : path_(std::move(path)), fd_(fd), handler_(std::move(handler)) {}

StatusServer::~StatusServer() {
  stop();
  ::close(fd_);
  ::unlink(path_.c_str());
}

void StatusServer::start() {
  thread_ = std::thread([this] { run(); });
}

void StatusServer::stop() noexcept {
  stop_.store(true, std::memory_order_relaxed);
  if (thread_.joinable()) thread_.join();
}

void StatusServer::run() {
  (void)set_current_thread_name("status");
  while (!stop_.load(std::memory_order_relaxed)) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const int c = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (c < 0) continue;
    std::string request;
    char buf[256];
    // One line, bounded in time and size: a silent client cannot hold the thread.
    const Nanos deadline = monotonic_ns() + 500'000'000;
    while (request.find('\n') == std::string::npos && request.size() < 1024 && monotonic_ns() < deadline) {
      pollfd q{c, POLLIN, 0};
      if (::poll(&q, 1, 50) <= 0) continue;
      const ssize_t n = ::read(c, buf, sizeof buf);
      if (n <= 0) break;
      request.append(buf, static_cast<std::size_t>(n));
    }
    while (!request.empty() && (request.back() == '\n' || request.back() == '\r')) request.pop_back();
    const std::string reply = handler_(request);
    std::size_t off = 0;
    while (off < reply.size()) {
      const ssize_t n = ::send(c, reply.data() + off, reply.size() - off, MSG_NOSIGNAL);
      if (n <= 0) break;
      off += static_cast<std::size_t>(n);
    }
    ::close(c);
  }
}

Result<std::string> status_request(const std::string& path, std::string_view request, int timeout_ms) {
  auto addr = address(path);
  if (!addr) return std::unexpected(addr.error());
  auto fd = posix_call("socket(AF_UNIX)", [] { return ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0); });
  if (!fd) return std::unexpected(fd.error());
  auto c = posix_call("connect(" + path + ")",
                      [&] { return ::connect(*fd, reinterpret_cast<const sockaddr*>(&*addr), sizeof *addr); });
  if (!c) {
    ::close(*fd);
    return std::unexpected(c.error().context("is rangesiftd running?"));
  }
  std::string line(request);
  line += '\n';
  (void)::send(*fd, line.data(), line.size(), MSG_NOSIGNAL);
  std::string reply;
  char buf[4096];
  for (;;) {
    pollfd p{*fd, POLLIN, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r <= 0) {
      ::close(*fd);
      return fail(Errc::timeout, path + ": no reply from rangesiftd within " + std::to_string(timeout_ms) + " ms");
    }
    const ssize_t n = ::read(*fd, buf, sizeof buf);
    if (n <= 0) break;
    reply.append(buf, static_cast<std::size_t>(n));
  }
  ::close(*fd);
  return reply;
}

}  // namespace rangesift::daemon
