#pragma once
// Lets a consumer sleep until a producer has pushed, with a timeout, on a futex. The producer pays a
// syscall only while someone is actually waiting, so a busy pipeline runs without kernel entries.
#include <atomic>
#include <cstdint>

#include "base/clock.hpp"

namespace rangesift::ipc {

class WakeSignal {
 public:
  // Producer, after publishing an item.
  void notify() noexcept;
  // Consumer: the epoch to pass to wait(), read *before* re-checking the queue.
  [[nodiscard]] std::uint32_t epoch() const noexcept { return epoch_.load(std::memory_order_seq_cst); }
  // Consumer: sleeps until notify() moved past `seen_epoch`, or `timeout_ns` elapsed. Returns false on timeout.
  bool wait(std::uint32_t seen_epoch, Nanos timeout_ns) noexcept;
  // Wakes every waiter (shutdown).
  void notify_all() noexcept;

 private:
  // seq_cst on epoch_ and waiters_ (both sides) is the Dekker pattern: either the producer sees the
  // waiter and wakes it, or the waiter sees the new epoch and does not sleep. Weaker orders lose wake-ups.
  std::atomic<std::uint32_t> epoch_{0};
  std::atomic<std::uint32_t> waiters_{0};
};

}  // namespace rangesift::ipc
