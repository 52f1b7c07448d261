#include "bench/transport/socket_link.hpp"

#include <arpa/inet.h>
#include <linux/sockios.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "bench/transport/wire.hpp"

namespace rangesift::bench {
namespace {

struct ChunkHeader {
  std::uint64_t seq;
  std::uint32_t index;
  std::uint32_t count;
};

// Room for about two frames in each direction's kernel buffers: a bounded queue, as in the thesis' setup.
constexpr int kSocketBuffer = static_cast<int>(2 * kMessageBytes);

int poll_in(int fd, Nanos timeout_ns) {
  pollfd p{fd, POLLIN, 0};
  const int ms = static_cast<int>(timeout_ns / 1'000'000);
  return ::poll(&p, 1, ms < 1 ? 1 : ms);
}

}  // namespace

int checked(int rc, const std::string& what) {
  if (rc < 0) throw std::runtime_error(what + ": " + std::strerror(errno));
  return rc;
}

TcpPair make_tcp_pair() {
  const int listener = checked(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0), "socket(tcp listener)");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  checked(::bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr), "bind(127.0.0.1:0)");
  checked(::listen(listener, 1), "listen");
  socklen_t len = sizeof addr;
  checked(::getsockname(listener, reinterpret_cast<sockaddr*>(&addr), &len), "getsockname");
  TcpPair pair;
  pair.sender = checked(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0), "socket(tcp)");
  const int one = 1;
  checked(::setsockopt(pair.sender, SOL_SOCKET, SO_SNDBUF, &kSocketBuffer, sizeof kSocketBuffer), "SO_SNDBUF");
  checked(::setsockopt(pair.sender, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one), "TCP_NODELAY");
  checked(::connect(pair.sender, reinterpret_cast<sockaddr*>(&addr), sizeof addr), "connect(127.0.0.1)");
  pair.receiver = checked(::accept4(listener, nullptr, nullptr, SOCK_CLOEXEC), "accept");
  checked(::setsockopt(pair.receiver, SOL_SOCKET, SO_RCVBUF, &kSocketBuffer, sizeof kSocketBuffer), "SO_RCVBUF");
  ::close(listener);
  return pair;
}

TcpInbox::TcpInbox(int fd) : fd_(fd), buffer_(kMessageBytes) {}

const std::byte* TcpInbox::receive(Nanos timeout_ns) {
  if (poll_in(fd_, timeout_ns) <= 0) return nullptr;
  std::size_t got = 0;
  while (got < kMessageBytes) {
    const ssize_t n = ::recv(fd_, buffer_.data() + got, kMessageBytes - got, MSG_WAITALL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return nullptr;  // peer closed at shutdown
    got += static_cast<std::size_t>(n);
  }
  return buffer_.data();
}

TcpOutbox::TcpOutbox(std::vector<int> fds) : fds_(std::move(fds)), buffer_(kMessageBytes) {}

std::uint32_t TcpOutbox::send() {
  std::uint32_t dropped = 0;
  for (const int fd : fds_) {
    int queued = 0;
    // Bytes not yet taken by the reader: if a whole frame is still waiting, the reader is behind.
    if (::ioctl(fd, SIOCOUTQ, &queued) == 0 && static_cast<std::size_t>(queued) >= kMessageBytes) {
      ++dropped;
      continue;
    }
    std::size_t sent = 0;
    while (sent < kMessageBytes) {
      const ssize_t n = ::send(fd, buffer_.data() + sent, kMessageBytes - sent, MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return dropped + 1;
      sent += static_cast<std::size_t>(n);
    }
  }
  return dropped;
}

McastGroup make_group(int index, int port_base) {
  McastGroup g;
  g.address.sin_family = AF_INET;
  g.address.sin_port = htons(static_cast<std::uint16_t>(port_base + index));
  g.address.sin_addr.s_addr = htonl((239u << 24) | (255u << 16) | (77u << 8) | static_cast<unsigned>(index + 1));
  return g;
}

int make_mcast_receiver(const McastGroup& group) {
  const int fd = checked(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0), "socket(udp)");
  const int one = 1;
  checked(::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one), "SO_REUSEADDR");
  // Bound to the group address, so other groups on the same port never reach this socket.
  checked(::bind(fd, reinterpret_cast<const sockaddr*>(&group.address), sizeof group.address), "bind(group)");
  ip_mreq mreq{};
  mreq.imr_multiaddr = group.address.sin_addr;
  mreq.imr_interface.s_addr = htonl(INADDR_LOOPBACK);
  checked(::setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq), "IP_ADD_MEMBERSHIP(lo)");
  // Four frames of kernel buffer; beyond that the kernel drops datagrams, as multicast does.
  const int rcvbuf = static_cast<int>(4 * kMessageBytes);
  if (::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof rcvbuf) != 0) {
    checked(::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf), "SO_RCVBUF");
  }
  return fd;
}

int make_mcast_sender() {
  const int fd = checked(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0), "socket(udp)");
  in_addr lo{};
  lo.s_addr = htonl(INADDR_LOOPBACK);
  checked(::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &lo, sizeof lo), "IP_MULTICAST_IF(127.0.0.1)");
  const unsigned char loop = 1;
  const unsigned char ttl = 0;  // host-local: the datagrams never leave this machine
  checked(::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop), "IP_MULTICAST_LOOP");
  checked(::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl), "IP_MULTICAST_TTL");
  const int sndbuf = static_cast<int>(2 * kMessageBytes);
  checked(::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &sndbuf, sizeof sndbuf), "SO_SNDBUF");
  return fd;
}

McastOutbox::McastOutbox(int fd, McastGroup group, std::size_t chunk_payload)
    : fd_(fd), group_(group), chunk_(chunk_payload), message_(kMessageBytes), datagram_(sizeof(ChunkHeader) + chunk_) {}

std::uint32_t McastOutbox::send() {
  const auto count = static_cast<std::uint32_t>((kMessageBytes + chunk_ - 1) / chunk_);
  ChunkHeader h{header_of(message_.data())->seq, 0, count};
  std::uint32_t failed = 0;
  for (std::uint32_t i = 0; i < count; ++i) {
    h.index = i;
    const std::size_t offset = std::size_t{i} * chunk_;
    const std::size_t n = std::min(chunk_, kMessageBytes - offset);
    std::memcpy(datagram_.data(), &h, sizeof h);
    std::memcpy(datagram_.data() + sizeof h, message_.data() + offset, n);
    if (::sendto(fd_, datagram_.data(), sizeof h + n, 0, reinterpret_cast<const sockaddr*>(&group_.address),
                 sizeof group_.address) < 0) {
      failed = 1;
    }
  }
  return failed;
}

McastInbox::McastInbox(int fd, std::size_t chunk_payload)
    : fd_(fd),
      chunk_(chunk_payload),
      chunks_per_message_(static_cast<std::uint32_t>((kMessageBytes + chunk_payload - 1) / chunk_payload)),
      message_(kMessageBytes),
      datagram_(sizeof(ChunkHeader) + chunk_payload),
      have_(chunks_per_message_, 0) {}

const std::byte* McastInbox::receive(Nanos timeout_ns) {
  const Nanos deadline = monotonic_ns() + timeout_ns;
  for (;;) {
    const Nanos left = deadline - monotonic_ns();
    if (left <= 0 || poll_in(fd_, left) <= 0) return nullptr;
    const ssize_t n = ::recv(fd_, datagram_.data(), datagram_.size(), MSG_DONTWAIT);
    if (n < static_cast<ssize_t>(sizeof(ChunkHeader))) continue;
    ChunkHeader h;
    std::memcpy(&h, datagram_.data(), sizeof h);
    if (h.count != chunks_per_message_ || h.index >= h.count) continue;  // not ours
    if (h.seq != current_seq_) {
      if (have_count_ > 0) ++incomplete_;  // a newer frame started: the old one lost a datagram
      current_seq_ = h.seq;
      have_count_ = 0;
      std::fill(have_.begin(), have_.end(), std::uint8_t{0});
    }
    if (have_[h.index]) continue;
    const std::size_t offset = std::size_t{h.index} * chunk_;
    const std::size_t payload = static_cast<std::size_t>(n) - sizeof h;
    if (offset + payload > kMessageBytes) continue;
    std::memcpy(message_.data() + offset, datagram_.data() + sizeof h, payload);
    have_[h.index] = 1;
    if (++have_count_ == chunks_per_message_) {
      have_count_ = 0;
      current_seq_ = ~std::uint64_t{0};
      return message_.data();
    }
  }
}

}  // namespace rangesift::bench
