#pragma once
// A fixed-size buffer pool allocated once at start-up. Acquire/release are lock-free from any thread
// (a tagged Treiber stack of indices), so the producer that takes a buffer and the consumer that gives it
// back need no lock and the frame path never calls malloc.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include "base/error.hpp"
#include "base/frame.hpp"

namespace rangesift {

class FramePool {
 public:
  static constexpr std::size_t kAlignment = 64;
  using Index = std::uint32_t;

  // `count` buffers of `bytes` each (rounded up to kAlignment). Throws std::bad_alloc at start-up only.
  FramePool(std::string name, std::uint32_t count, std::size_t bytes);
  FramePool(const FramePool&) = delete;
  FramePool& operator=(const FramePool&) = delete;
  ~FramePool();

  // A buffer comes out with one reference; retain() adds one (a frame held by two stages, e.g. the fuser
  // pairing one colour frame with two range frames); release() drops one and frees the buffer at zero.
  [[nodiscard]] std::optional<Index> acquire() noexcept;
  void retain(Index i) noexcept { refs_[i].fetch_add(1, std::memory_order_relaxed); }
  void release(Index i) noexcept;
  [[nodiscard]] std::uint32_t references(Index i) const noexcept { return refs_[i].load(std::memory_order_relaxed); }

  [[nodiscard]] std::span<std::byte> data(Index i) noexcept {
    return {storage_.get() + static_cast<std::size_t>(i) * stride_, bytes_};
  }
  [[nodiscard]] std::span<const std::byte> data(Index i) const noexcept {
    return {storage_.get() + static_cast<std::size_t>(i) * stride_, bytes_};
  }
  [[nodiscard]] FrameMeta& meta(Index i) noexcept { return meta_[i]; }
  [[nodiscard]] const FrameMeta& meta(Index i) const noexcept { return meta_[i]; }

  [[nodiscard]] std::uint32_t capacity() const noexcept { return count_; }
  [[nodiscard]] std::size_t buffer_bytes() const noexcept { return bytes_; }
  [[nodiscard]] std::uint32_t available() const noexcept { return free_count_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t exhausted_count() const noexcept { return exhausted_.load(std::memory_order_relaxed); }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

 private:
  struct AlignedFree {
    void operator()(std::byte* p) const noexcept;
  };
  static constexpr Index kNil = 0xffffffffu;

  std::string name_;
  std::uint32_t count_;
  std::size_t bytes_;
  std::size_t stride_;
  std::unique_ptr<std::byte[], AlignedFree> storage_;
  std::unique_ptr<FrameMeta[]> meta_;
  std::unique_ptr<std::atomic<Index>[]> next_;
  std::unique_ptr<std::atomic<std::uint32_t>[]> refs_;
  // Low 32 bits: index of the top free buffer; high 32 bits: a tag bumped on every pop so a stale CAS (ABA) fails.
  std::atomic<std::uint64_t> head_;
  std::atomic<std::uint32_t> free_count_;
  std::atomic<std::uint64_t> exhausted_{0};
};

// Unique ownership of one pool buffer; returns it to the pool when destroyed. Moves into/out of rings as a
// plain index via release()/adopt().
class PooledBuffer {
 public:
  PooledBuffer() noexcept = default;
  PooledBuffer(FramePool& pool, FramePool::Index i) noexcept : pool_(&pool), index_(i) {}
  PooledBuffer(PooledBuffer&& o) noexcept : pool_(std::exchange(o.pool_, nullptr)), index_(o.index_) {}
  PooledBuffer& operator=(PooledBuffer&& o) noexcept {
    if (this != &o) {
      reset();
      pool_ = std::exchange(o.pool_, nullptr);
      index_ = o.index_;
    }
    return *this;
  }
  PooledBuffer(const PooledBuffer&) = delete;
  PooledBuffer& operator=(const PooledBuffer&) = delete;
  // A second owner of the same buffer (reference counted).
  [[nodiscard]] PooledBuffer share() const noexcept {
    PooledBuffer copy;
    if (pool_) {
      pool_->retain(index_);
      copy.pool_ = pool_;
      copy.index_ = index_;
    }
    return copy;
  }
  ~PooledBuffer() { reset(); }

  static std::optional<PooledBuffer> acquire(FramePool& pool) noexcept {
    auto i = pool.acquire();
    if (!i) return std::nullopt;
    return PooledBuffer(pool, *i);
  }

  [[nodiscard]] explicit operator bool() const noexcept { return pool_ != nullptr; }
  [[nodiscard]] FramePool::Index index() const noexcept { return index_; }
  [[nodiscard]] FrameMeta& meta() noexcept { return pool_->meta(index_); }
  [[nodiscard]] std::span<std::byte> data() noexcept { return pool_->data(index_); }
  [[nodiscard]] FramePool* pool() const noexcept { return pool_; }

  // Gives up ownership without returning the buffer (the index travels through a ring).
  FramePool::Index release() noexcept {
    pool_ = nullptr;
    return index_;
  }
  void reset() noexcept {
    if (pool_) std::exchange(pool_, nullptr)->release(index_);
  }

 private:
  FramePool* pool_ = nullptr;
  FramePool::Index index_ = 0;
};

}  // namespace rangesift
