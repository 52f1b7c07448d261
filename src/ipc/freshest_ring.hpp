#pragma once
// Freshest-frame single-producer/single-consumer ring (the idea of iceoryx's spsc_sofi): when full, push()
// evicts the *oldest* entry and hands it back to the producer, which returns its buffer to the pool. So a
// slow consumer never blocks the producer, always sees the newest frames, and nothing leaks.
//
// Entries are small trivially-copyable tokens held in lock-free atomics (a pool index plus a frame id,
// 8 bytes): the producer and the consumer may race for the oldest slot, and the loser of that race re-reads,
// which is only well-defined if a slot read is atomic. Ownership of a slot is decided by one CAS on head_.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <type_traits>

#include "base/clock.hpp"
#include "ipc/pop_wait.hpp"
#include "ipc/spsc_ring.hpp"
#include "ipc/wake_signal.hpp"

namespace rangesift::ipc {

template <class T>
class FreshestRing {
  static_assert(std::is_trivially_copyable_v<T>, "FreshestRing carries tokens (pool index + id), not objects");
  static_assert(std::atomic<T>::is_always_lock_free, "token must fit a lock-free atomic (<= 8 bytes)");

 public:
  struct PushResult {
    std::optional<T> evicted;  // the oldest entry, now owned by the caller again
  };

  explicit FreshestRing(std::size_t capacity)
      : capacity_(capacity), slots_(std::make_unique<std::atomic<T>[]>(capacity)) {
    if (capacity == 0) throw std::invalid_argument("FreshestRing capacity must be > 0");
  }

  // Producer. Never fails; returns the evicted entry when the ring was full.
  PushResult push(T item) noexcept {
    PushResult result;
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);  // own counter
    // acquire: if the consumer advanced head_, its read of that slot happened before; we may overwrite it.
    std::uint64_t head = head_.load(std::memory_order_acquire);
    while (tail - head == capacity_) {
      // Full: take the oldest slot. acq_rel: wins the slot against a concurrent pop of the same entry.
      if (head_.compare_exchange_strong(head, head + 1, std::memory_order_acq_rel, std::memory_order_acquire)) {
        result.evicted = slots_[head % capacity_].load(std::memory_order_relaxed);
        drops_.fetch_add(1, std::memory_order_relaxed);
        break;
      }
      // The consumer popped it first (head changed): no longer full.
    }
    // relaxed: published by the release store of tail_ below.
    slots_[tail % capacity_].store(item, std::memory_order_relaxed);
    tail_.store(tail + 1, std::memory_order_release);
    signal_.notify();
    return result;
  }

  // Consumer.
  [[nodiscard]] std::optional<T> try_pop() noexcept {
    std::uint64_t head = head_.load(std::memory_order_relaxed);
    for (;;) {
      // acquire: pairs with the producer's release of tail_: the slot's token is visible.
      const std::uint64_t tail = tail_.load(std::memory_order_acquire);
      if (head == tail) return std::nullopt;
      const T value = slots_[head % capacity_].load(std::memory_order_relaxed);
      // acq_rel: release tells the producer we are done reading the slot; if the producer evicted this
      // entry meanwhile the CAS fails, `value` may be stale or already overwritten, and we try the next one.
      if (head_.compare_exchange_strong(head, head + 1, std::memory_order_acq_rel, std::memory_order_relaxed)) {
        return value;
      }
    }
  }

  [[nodiscard]] std::optional<T> pop_wait(Nanos timeout_ns, int spin = 0) noexcept {
    return ipc::pop_wait(signal_, anticipator_, timeout_ns, spin, [this] { return try_pop(); });
  }
  // Consumer: learn the producer's cadence and poll for `window_ns` around each expected arrival instead of
  // sleeping through it (see ArrivalAnticipator); 0 turns it off. Call from the consumer thread.
  void anticipate(Nanos window_ns) noexcept { anticipator_ = ArrivalAnticipator(window_ns); }

  [[nodiscard]] std::size_t size() const noexcept {
    const std::uint64_t h = head_.load(std::memory_order_acquire);
    const std::uint64_t t = tail_.load(std::memory_order_acquire);
    return t >= h ? static_cast<std::size_t>(t - h) : 0;
  }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] std::uint64_t drops() const noexcept { return drops_.load(std::memory_order_relaxed); }
  void wake() noexcept { signal_.notify_all(); }

 private:
  const std::size_t capacity_;
  std::unique_ptr<std::atomic<T>[]> slots_;
  // 64-bit running counters: they never wrap in practice (584 years at 1 GHz), so no ABA on head_.
  alignas(kCacheLine) std::atomic<std::uint64_t> tail_{0};
  alignas(kCacheLine) std::atomic<std::uint64_t> head_{0};
  alignas(kCacheLine) std::atomic<std::uint64_t> drops_{0};
  alignas(kCacheLine) WakeSignal signal_;
  alignas(kCacheLine) ArrivalAnticipator anticipator_;  // consumer-owned
};

}  // namespace rangesift::ipc
