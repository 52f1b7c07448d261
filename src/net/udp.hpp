#pragma once
// UDP endpoints for result datagrams. The sender never blocks the pipeline: the socket is non-blocking, a failed
// send is counted and logged at most once a second. The receiver is what `rangesift listen` and tests use.
#include <atomic>
#include <cstdint>
#include <span>
#include <string>

#include "base/error.hpp"
#include "base/log.hpp"

namespace rangesift::net {

enum class Mode : std::uint8_t { broadcast, multicast, unicast };

struct Endpoint {
  Mode mode = Mode::broadcast;
  std::string address = "255.255.255.255";  // IPv4 destination (broadcast address, multicast group or host)
  std::uint16_t port = 47800;
  std::string interface;  // network interface name ("eth0", "lo"); empty = routing table decides
  int ttl = 1;            // IP TTL (multicast/unicast hops)
  bool loopback = true;   // multicast: also deliver to sockets on this host
};

// RAII file descriptor.
class Fd {
 public:
  Fd() noexcept = default;
  explicit Fd(int fd) noexcept : fd_(fd) {}
  Fd(Fd&& o) noexcept : fd_(o.release()) {}
  Fd& operator=(Fd&& o) noexcept {
    if (this != &o) reset(o.release());
    return *this;
  }
  ~Fd() { reset(); }
  [[nodiscard]] int get() const noexcept { return fd_; }
  int release() noexcept {
    const int f = fd_;
    fd_ = -1;
    return f;
  }
  void reset(int fd = -1) noexcept;
  [[nodiscard]] explicit operator bool() const noexcept { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

class Sender {
 public:
  static Result<Sender> open(const Endpoint& ep);
  Sender(Sender&&) noexcept;
  Sender& operator=(Sender&&) = delete;
  ~Sender();

  // Non-blocking; returns false (counted, rate-limited log) when the kernel refused the datagram.
  bool send(std::span<const std::uint8_t> bytes) noexcept;
  [[nodiscard]] std::uint64_t sent() const noexcept { return sent_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t failures() const noexcept { return failures_.load(std::memory_order_relaxed); }
  // The socket, for inspection (tests read its options back with getsockopt).
  [[nodiscard]] int native_handle() const noexcept { return fd_.get(); }

 private:
  Sender() = default;
  Fd fd_;
  unsigned char addr_[16]{};  // sockaddr_in
  std::atomic<std::uint64_t> sent_{0};
  std::atomic<std::uint64_t> failures_{0};
  log::RateLimit limit_{1'000'000'000, 1};
};

class Receiver {
 public:
  // Binds the endpoint's port on all addresses (SO_REUSEADDR, so several listeners on one host each get a copy of
  // broadcast/multicast datagrams) and joins the multicast group if the mode is multicast.
  static Result<Receiver> open(const Endpoint& ep);
  // Waits up to timeout_ms; returns the datagram size, 0 on timeout. `from`, if given, gets the sender as
  // "address:port" (so a bad datagram can be reported with where it came from).
  Result<std::size_t> receive(std::span<std::uint8_t> buffer, int timeout_ms, std::string* from = nullptr);

 private:
  Fd fd_;
};

}  // namespace rangesift::net
