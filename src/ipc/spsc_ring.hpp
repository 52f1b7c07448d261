#pragma once
// Lossless bounded single-producer/single-consumer ring (rigtorp / iceoryx spsc_fifo layout): the producer
// owns tail_, the consumer owns head_, each on its own cache line; each side caches the other's index
// so the common case touches one shared line.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "base/clock.hpp"
#include "ipc/pop_wait.hpp"
#include "ipc/wake_signal.hpp"

namespace rangesift::ipc {

inline constexpr std::size_t kCacheLine = 64;

template <class T>
class SpscRing {
  static_assert(std::is_nothrow_move_constructible_v<T> && std::is_nothrow_destructible_v<T>);

 public:
  explicit SpscRing(std::size_t capacity) : capacity_(capacity), slots_(std::allocator<Slot>().allocate(capacity + 1)) {
    if (capacity == 0) throw std::invalid_argument("SpscRing capacity must be > 0");
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;
  ~SpscRing() {
    while (try_pop()) {
    }
    std::allocator<Slot>().deallocate(slots_, capacity_ + 1);
  }

  // Producer. False when full (the item is not moved from).
  [[nodiscard]] bool try_push(T& item) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);  // own index
    const std::size_t next = tail == capacity_ ? 0 : tail + 1;
    if (next == head_cache_) {
      // acquire: the consumer's release store of head_ means it has finished moving out of that slot.
      head_cache_ = head_.load(std::memory_order_acquire);
      if (next == head_cache_) return false;
    }
    new (&slots_[tail].storage) T(std::move(item));
    // release: the slot's contents become visible to the consumer's acquire load of tail_.
    tail_.store(next, std::memory_order_release);
    signal_.notify();
    return true;
  }
  [[nodiscard]] bool try_push(T&& item) noexcept { return try_push(item); }

  // Consumer.
  [[nodiscard]] std::optional<T> try_pop() noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);  // own index
    if (head == tail_cache_) {
      // acquire: pairs with the producer's release store; the slot is fully constructed.
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_) return std::nullopt;
    }
    T* p = std::launder(reinterpret_cast<T*>(&slots_[head].storage));
    std::optional<T> out(std::move(*p));
    p->~T();
    // release: our move-out happens-before the producer reuses the slot.
    head_.store(head == capacity_ ? 0 : head + 1, std::memory_order_release);
    return out;
  }

  // Consumer: waits up to timeout_ns for an item (futex; `spin` tries first).
  [[nodiscard]] std::optional<T> pop_wait(Nanos timeout_ns, int spin = 0) noexcept {
    return ipc::pop_wait(signal_, anticipator_, timeout_ns, spin, [this] { return try_pop(); });
  }
  // Consumer: learn the producer's cadence and poll for `window_ns` around each expected arrival instead of
  // sleeping through it (see ArrivalAnticipator); 0 turns it off. Call from the consumer thread.
  void anticipate(Nanos window_ns) noexcept { anticipator_ = ArrivalAnticipator(window_ns); }

  // Approximate (exact when called from either endpoint with the other idle).
  [[nodiscard]] std::size_t size() const noexcept {
    const std::size_t t = tail_.load(std::memory_order_acquire);
    const std::size_t h = head_.load(std::memory_order_acquire);
    return t >= h ? t - h : t + capacity_ + 1 - h;
  }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  // Wakes a waiting consumer without an item (shutdown).
  void wake() noexcept { signal_.notify_all(); }

 private:
  struct Slot {
    alignas(T) unsigned char storage[sizeof(T)];
  };
  const std::size_t capacity_;
  Slot* const slots_;
  alignas(kCacheLine) std::atomic<std::size_t> tail_{0};
  std::size_t head_cache_ = 0;  // producer's copy of head_
  alignas(kCacheLine) std::atomic<std::size_t> head_{0};
  std::size_t tail_cache_ = 0;  // consumer's copy of tail_
  alignas(kCacheLine) WakeSignal signal_;
  alignas(kCacheLine) ArrivalAnticipator anticipator_;  // consumer-owned
};

}  // namespace rangesift::ipc
