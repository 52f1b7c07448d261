#include "net/udp.hpp"

#include <arpa/inet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "base/posix.hpp"

namespace rangesift::net {
namespace {

Status set_opt(int fd, int level, int name, const void* value, socklen_t len, const char* what) {
  auto r = posix_call(what, [&] { return ::setsockopt(fd, level, name, value, len); });
  if (!r) return std::unexpected(r.error());
  return {};
}

Result<in_addr> parse_ipv4(const std::string& text) {
  in_addr a{};
  if (::inet_pton(AF_INET, text.c_str(), &a) != 1) {
    return fail(Errc::invalid_argument, "address \"" + text + "\": not an IPv4 address (e.g. 192.168.1.255)");
  }
  return a;
}

// The IPv4 address of an interface (for IP_MULTICAST_IF).
Result<in_addr> interface_address(int fd, const std::string& name) {
  ifreq req{};
  if (name.size() >= sizeof req.ifr_name)
    return fail(Errc::invalid_argument, "interface \"" + name + "\": name too long");
  std::memcpy(req.ifr_name, name.c_str(), name.size());
  auto r = posix_call("SIOCGIFADDR(" + name + ")", [&] { return ::ioctl(fd, SIOCGIFADDR, &req); });
  if (!r) return std::unexpected(r.error());
  sockaddr_in sin{};
  std::memcpy(&sin, &req.ifr_addr, sizeof sin);
  return sin.sin_addr;
}

}  // namespace

void Fd::reset(int fd) noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
}

Sender::Sender(Sender&& o) noexcept : fd_(std::move(o.fd_)), limit_(o.limit_) {
  std::memcpy(addr_, o.addr_, sizeof addr_);
  sent_.store(o.sent_.load());
  failures_.store(o.failures_.load());
}

Sender::~Sender() = default;

Result<Sender> Sender::open(const Endpoint& ep) {
  auto dest = parse_ipv4(ep.address);
  if (!dest) return std::unexpected(dest.error());
  const bool is_multicast = IN_MULTICAST(ntohl(dest->s_addr));
  if (ep.mode == Mode::multicast && !is_multicast) {
    return fail(Errc::invalid_argument, "output.address \"" + ep.address + "\": not a multicast group (224.0.0.0/4)");
  }
  auto fd = posix_call("socket(AF_INET, SOCK_DGRAM)",
                       [] { return ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0); });
  if (!fd) return std::unexpected(fd.error());
  Sender s;
  s.fd_.reset(*fd);
  const int one = 1;
  const int ttl = ep.ttl;
  if (ep.mode == Mode::broadcast) {
    if (auto st = set_opt(*fd, SOL_SOCKET, SO_BROADCAST, &one, sizeof one, "SO_BROADCAST"); !st) {
      return std::unexpected(st.error());
    }
  }
  if (ep.mode == Mode::multicast) {
    const unsigned char mttl = static_cast<unsigned char>(ttl);
    const unsigned char loop = ep.loopback ? 1 : 0;
    if (auto st = set_opt(*fd, IPPROTO_IP, IP_MULTICAST_TTL, &mttl, sizeof mttl, "IP_MULTICAST_TTL"); !st) {
      return std::unexpected(st.error());
    }
    if (auto st = set_opt(*fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop, "IP_MULTICAST_LOOP"); !st) {
      return std::unexpected(st.error());
    }
    if (!ep.interface.empty()) {
      auto ifaddr = interface_address(*fd, ep.interface);
      if (!ifaddr) return std::unexpected(ifaddr.error().context("output.interface"));
      if (auto st = set_opt(*fd, IPPROTO_IP, IP_MULTICAST_IF, &*ifaddr, sizeof *ifaddr, "IP_MULTICAST_IF"); !st) {
        return std::unexpected(st.error());
      }
    }
  } else {
    if (ttl > 0) {
      if (auto st = set_opt(*fd, IPPROTO_IP, IP_TTL, &ttl, sizeof ttl, "IP_TTL"); !st)
        return std::unexpected(st.error());
    }
    if (!ep.interface.empty()) {
      // Needs CAP_NET_RAW; the daemon runs as root or with that capability when an interface is named.
      if (auto st = set_opt(*fd, SOL_SOCKET, SO_BINDTODEVICE, ep.interface.c_str(),
                            static_cast<socklen_t>(ep.interface.size()), "SO_BINDTODEVICE");
          !st) {
        return std::unexpected(st.error().context("output.interface \"" + ep.interface + "\""));
      }
    }
  }
  sockaddr_in sin{};
  sin.sin_family = AF_INET;
  sin.sin_port = htons(ep.port);
  sin.sin_addr = *dest;
  static_assert(sizeof sin <= sizeof s.addr_);
  std::memcpy(s.addr_, &sin, sizeof sin);
  return s;
}

bool Sender::send(std::span<const std::uint8_t> bytes) noexcept {
  const ssize_t n = ::sendto(fd_.get(), bytes.data(), bytes.size(), MSG_DONTWAIT,
                             reinterpret_cast<const sockaddr*>(addr_), sizeof(sockaddr_in));
  if (n == static_cast<ssize_t>(bytes.size())) {
    sent_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  const int err = errno;
  const auto total = failures_.fetch_add(1, std::memory_order_relaxed) + 1;
  if (limit_.allow()) {
    RS_LOG(warning, "net", "result send failed: %s (%llu failures so far, %llu messages suppressed)",
           std::strerror(err), static_cast<unsigned long long>(total),
           static_cast<unsigned long long>(limit_.suppressed()));
  }
  return false;
}

Result<Receiver> Receiver::open(const Endpoint& ep) {
  auto fd = posix_call("socket(AF_INET, SOCK_DGRAM)", [] { return ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0); });
  if (!fd) return std::unexpected(fd.error());
  Receiver r;
  r.fd_.reset(*fd);
  const int one = 1;
  if (auto st = set_opt(*fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one, "SO_REUSEADDR"); !st) {
    return std::unexpected(st.error());
  }
  sockaddr_in sin{};
  sin.sin_family = AF_INET;
  sin.sin_port = htons(ep.port);
  sin.sin_addr.s_addr = htonl(INADDR_ANY);
  if (ep.mode == Mode::unicast) {
    // Unicast: bind the destination address itself when it is local, so only our datagrams arrive.
    if (auto a = parse_ipv4(ep.address)) sin.sin_addr = *a;
  }
  auto b = posix_call("bind(UDP port " + std::to_string(ep.port) + ")",
                      [&] { return ::bind(*fd, reinterpret_cast<const sockaddr*>(&sin), sizeof sin); });
  if (!b) {
    sin.sin_addr.s_addr = htonl(INADDR_ANY);
    b = posix_call("bind(UDP port " + std::to_string(ep.port) + ")",
                   [&] { return ::bind(*fd, reinterpret_cast<const sockaddr*>(&sin), sizeof sin); });
    if (!b) return std::unexpected(b.error());
  }
  if (ep.mode == Mode::multicast) {
    auto group = parse_ipv4(ep.address);
    if (!group) return std::unexpected(group.error());
    ip_mreq mreq{};
    mreq.imr_multiaddr = *group;
    mreq.imr_interface.s_addr = htonl(INADDR_ANY);
    if (!ep.interface.empty()) {
      auto ifaddr = interface_address(*fd, ep.interface);
      if (!ifaddr) return std::unexpected(ifaddr.error());
      mreq.imr_interface = *ifaddr;
    }
    if (auto st = set_opt(*fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq, "IP_ADD_MEMBERSHIP"); !st) {
      return std::unexpected(st.error());
    }
  }
  return r;
}

Result<std::size_t> Receiver::receive(std::span<std::uint8_t> buffer, int timeout_ms, std::string* from) {
  pollfd p{fd_.get(), POLLIN, 0};
  const int n = ::poll(&p, 1, timeout_ms);
  if (n < 0) {
    if (errno == EINTR) return std::size_t{0};
    return fail(Errc::io, "poll(UDP)", errno);
  }
  if (n == 0) return std::size_t{0};
  sockaddr_in sender{};
  socklen_t sender_len = sizeof sender;
  auto got = posix_call("recv(UDP)", [&] {
    return ::recvfrom(fd_.get(), buffer.data(), buffer.size(), 0, reinterpret_cast<sockaddr*>(&sender), &sender_len);
  });
  if (!got) return std::unexpected(got.error());
  if (from != nullptr) {
    char text[INET_ADDRSTRLEN] = "?";
    ::inet_ntop(AF_INET, &sender.sin_addr, text, sizeof text);
    *from = std::string(text) + ":" + std::to_string(ntohs(sender.sin_port));
  }
  return static_cast<std::size_t>(*got);
}

}  // namespace rangesift::net
