#pragma once
// Between processes over the loopback interface only: TCP on 127.0.0.1, and UDP multicast with
// IP_MULTICAST_IF 127.0.0.1 + TTL 0 (never leaves the host). Sockets are made by the parent before fork();
// each child keeps the ends it uses.
#include <netinet/in.h>

#include <cstdint>
#include <string>
#include <vector>

#include "bench/transport/link.hpp"

namespace rangesift::bench {

// Throws std::runtime_error naming the call: socket set-up happens once at start-up.
int checked(int rc, const std::string& what);

struct TcpPair {
  int sender = -1;
  int receiver = -1;
};
// A connected TCP pair on 127.0.0.1 with small socket buffers (a few frames queue in the kernel, like YARP's).
TcpPair make_tcp_pair();

// Reads exactly one message per receive() from a stream socket.
class TcpInbox final : public Inbox {
 public:
  explicit TcpInbox(int fd);
  const std::byte* receive(Nanos timeout_ns) override;
  void release() override {}

 private:
  int fd_;
  std::vector<std::byte> buffer_;
};

// Writes to each socket whose send queue has room for a whole frame; otherwise drops the frame for that
// destination (a sender never blocks on a slow reader, as YARP's TCP carrier).
class TcpOutbox final : public Outbox {
 public:
  explicit TcpOutbox(std::vector<int> fds);
  std::byte* loan() override { return buffer_.data(); }
  std::uint32_t send() override;

 private:
  std::vector<int> fds_;
  std::vector<std::byte> buffer_;
};

struct McastGroup {
  sockaddr_in address{};  // 239.255.x.y : port
};
McastGroup make_group(int index, int port_base);
// A receiving socket joined to `group` on the loopback interface.
int make_mcast_receiver(const McastGroup& group);
// A sending socket: IP_MULTICAST_IF 127.0.0.1, IP_MULTICAST_LOOP 1, TTL 0.
int make_mcast_sender();

// Each message is cut into datagrams of `chunk_payload` bytes with a small chunk header; the receiver
// reassembles by sequence number and drops an incomplete frame as soon as a newer one starts.
inline constexpr std::size_t kLargeChunk = 57'632;  // 4 datagrams per frame, IP-fragmented on a 1500-byte MTU
inline constexpr std::size_t kMtuChunk = 1'456;     // 1472-byte UDP payload: one Ethernet frame each

class McastOutbox final : public Outbox {
 public:
  McastOutbox(int fd, McastGroup group, std::size_t chunk_payload);
  std::byte* loan() override { return message_.data(); }
  std::uint32_t send() override;

 private:
  int fd_;
  McastGroup group_;
  std::size_t chunk_;
  std::vector<std::byte> message_;
  std::vector<std::byte> datagram_;
};

class McastInbox final : public Inbox {
 public:
  McastInbox(int fd, std::size_t chunk_payload);
  const std::byte* receive(Nanos timeout_ns) override;
  void release() override {}
  [[nodiscard]] std::uint64_t incomplete_frames() const noexcept { return incomplete_; }

 private:
  int fd_;
  std::size_t chunk_;
  std::uint32_t chunks_per_message_;
  std::vector<std::byte> message_;
  std::vector<std::byte> datagram_;
  std::vector<std::uint8_t> have_;
  std::uint64_t current_seq_ = ~std::uint64_t{0};
  std::uint32_t have_count_ = 0;
  std::uint64_t incomplete_ = 0;
};

}  // namespace rangesift::bench
