#pragma once
// The scoreboard every component writes its counters into: one MAP_SHARED anonymous mapping made before
// fork(), so threads and child processes report the same way and the parent reads it after they exit.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>

#include "base/clock.hpp"

namespace rangesift::bench {

inline constexpr int kMaxComponents = 16;
inline constexpr int kMaxReceivers = 8;

struct ComponentSlot {
  std::atomic<Nanos> cpu_ns{0};  // user + system, the component's thread (threads) or process (processes)
  std::atomic<std::uint64_t> frames_in{0};
  std::atomic<std::uint64_t> frames_out{0};
  std::atomic<std::uint64_t> drops_out{0};  // frames the outgoing hop refused or evicted
};

struct ReceiverSlot {
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> samples{0};  // latencies stored (<= capacity)
};

struct Board {
  std::atomic<int> stop{0};
  std::atomic<int> ready{0};
  std::atomic<std::uint32_t> ack{0};  // synchronous mode: receiver's last sequence + 1 (a futex word)
  std::atomic<std::uint64_t> produced{0};
  std::atomic<std::uint64_t> producer_drops{0};
  std::atomic<Nanos> t_first_ns{0};
  std::atomic<Nanos> t_last_ns{0};
  ComponentSlot components[kMaxComponents];
  ReceiverSlot receivers[kMaxReceivers];
  std::uint64_t latency_capacity = 0;  // per receiver
  // followed by kMaxReceivers * latency_capacity Nanos
};

// An owning MAP_SHARED mapping (survives fork; children write, the parent reads).
class SharedBoard {
 public:
  explicit SharedBoard(std::uint64_t latency_capacity);
  SharedBoard(const SharedBoard&) = delete;
  SharedBoard& operator=(const SharedBoard&) = delete;
  ~SharedBoard();
  Board& board() noexcept { return *board_; }
  std::span<Nanos> latencies(int receiver) noexcept;

 private:
  Board* board_ = nullptr;
  std::size_t bytes_ = 0;
};

// Cross-process futex on the ack word.
void futex_wake_all(std::atomic<std::uint32_t>& word) noexcept;
void futex_wait(std::atomic<std::uint32_t>& word, std::uint32_t seen, Nanos timeout_ns) noexcept;

Nanos rusage_cpu_ns(bool whole_process) noexcept;

}  // namespace rangesift::bench
