#include "ipc/wake_signal.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>
#include <ctime>

namespace rangesift::ipc {
namespace {

// std::atomic<uint32_t> is layout-compatible with uint32_t on Linux (lock-free, no padding): the futex word.
long futex(std::atomic<std::uint32_t>* addr, int op, std::uint32_t val, const timespec* timeout) noexcept {
  return syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(addr), op, val, timeout, nullptr, 0);
}

}  // namespace

void WakeSignal::notify() noexcept {
  epoch_.fetch_add(1, std::memory_order_seq_cst);
  if (waiters_.load(std::memory_order_seq_cst) != 0) futex(&epoch_, FUTEX_WAKE_PRIVATE, 1, nullptr);
}

void WakeSignal::notify_all() noexcept {
  epoch_.fetch_add(1, std::memory_order_seq_cst);
  futex(&epoch_, FUTEX_WAKE_PRIVATE, INT_MAX, nullptr);
}

bool WakeSignal::wait(std::uint32_t seen_epoch, Nanos timeout_ns) noexcept {
  if (timeout_ns <= 0) return epoch_.load(std::memory_order_seq_cst) != seen_epoch;
  waiters_.fetch_add(1, std::memory_order_seq_cst);
  const Nanos deadline = monotonic_ns() + timeout_ns;
  bool woke = true;
  while (epoch_.load(std::memory_order_seq_cst) == seen_epoch) {
    const Nanos left = deadline - monotonic_ns();
    if (left <= 0) {
      woke = false;
      break;
    }
    const timespec ts{static_cast<time_t>(left / 1'000'000'000), static_cast<long>(left % 1'000'000'000)};
    // FUTEX_WAIT sleeps only if the word still equals seen_epoch: no lost wake-up between load and sleep.
    futex(&epoch_, FUTEX_WAIT_PRIVATE, seen_epoch, &ts);
  }
  waiters_.fetch_sub(1, std::memory_order_seq_cst);
  return woke;
}

}  // namespace rangesift::ipc
