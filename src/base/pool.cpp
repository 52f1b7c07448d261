#include "base/pool.hpp"

#include <cstdlib>
#include <new>
#include <stdexcept>

namespace rangesift {

void FramePool::AlignedFree::operator()(std::byte* p) const noexcept { std::free(p); }

FramePool::FramePool(std::string name, std::uint32_t count, std::size_t bytes)
    : name_(std::move(name)),
      count_(count),
      bytes_(bytes),
      stride_((bytes + kAlignment - 1) / kAlignment * kAlignment),
      meta_(std::make_unique<FrameMeta[]>(count)),
      next_(std::make_unique<std::atomic<Index>[]>(count)),
      refs_(std::make_unique<std::atomic<std::uint32_t>[]>(count)),
      head_(0),
      free_count_(count) {
  if (count == 0 || count == kNil) throw std::invalid_argument("FramePool " + name_ + ": count must be 1..2^32-2");
  void* mem = std::aligned_alloc(kAlignment, stride_ * count == 0 ? kAlignment : stride_ * count);
  if (mem == nullptr) throw std::bad_alloc();
  storage_.reset(static_cast<std::byte*>(mem));
  for (Index i = 0; i < count; ++i) next_[i].store(i + 1 < count ? i + 1 : kNil, std::memory_order_relaxed);
  head_.store(0, std::memory_order_release);
}

FramePool::~FramePool() = default;

std::optional<FramePool::Index> FramePool::acquire() noexcept {
  // acquire on load: we read next_[top], written by the release() that pushed `top`.
  std::uint64_t head = head_.load(std::memory_order_acquire);
  for (;;) {
    const Index top = static_cast<Index>(head & 0xffffffffu);
    if (top == kNil) {
      exhausted_.fetch_add(1, std::memory_order_relaxed);
      return std::nullopt;
    }
    const Index next = next_[top].load(std::memory_order_relaxed);
    const std::uint64_t tag = (head >> 32) + 1;
    // acq_rel: acquire pairs with the releasing push; release orders our read of next_ before a later push.
    // If another thread popped `top` and pushed it back meanwhile, the tag differs and the CAS fails (no ABA).
    if (head_.compare_exchange_weak(head, (tag << 32) | next, std::memory_order_acq_rel, std::memory_order_acquire)) {
      free_count_.fetch_sub(1, std::memory_order_relaxed);
      refs_[top].store(1, std::memory_order_relaxed);
      return top;
    }
  }
}

void FramePool::release(Index i) noexcept {
  // acq_rel: the last owner must see every other owner's accesses to the buffer before it is reused.
  if (refs_[i].fetch_sub(1, std::memory_order_acq_rel) != 1) return;
  std::uint64_t head = head_.load(std::memory_order_relaxed);
  for (;;) {
    next_[i].store(static_cast<Index>(head & 0xffffffffu), std::memory_order_relaxed);
    // release: publishes next_[i] (and the caller's last writes to the buffer) to the acquirer.
    // The tag is kept: only pops need to bump it for ABA safety.
    const std::uint64_t desired = (head & 0xffffffff00000000ull) | i;
    if (head_.compare_exchange_weak(head, desired, std::memory_order_release, std::memory_order_relaxed)) {
      free_count_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
  }
}

}  // namespace rangesift
