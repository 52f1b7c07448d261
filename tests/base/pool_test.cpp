#include "base/pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>
#include <vector>

namespace rangesift {
namespace {

TEST(FramePool, BuffersAreAlignedAndDistinct) {
  FramePool pool("test", 4, 1000);
  std::set<std::byte*> seen;
  std::vector<FramePool::Index> taken;
  for (int i = 0; i < 4; ++i) {
    auto idx = pool.acquire();
    ASSERT_TRUE(idx.has_value());
    auto span = pool.data(*idx);
    EXPECT_EQ(span.size(), 1000u);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(span.data()) % FramePool::kAlignment, 0u);
    EXPECT_TRUE(seen.insert(span.data()).second);
    taken.push_back(*idx);
  }
  EXPECT_EQ(pool.available(), 0u);
  for (auto i : taken) pool.release(i);
  EXPECT_EQ(pool.available(), 4u);
}

TEST(FramePool, ExhaustionIsAValueNotACrash) {
  FramePool pool("test", 2, 64);
  auto a = PooledBuffer::acquire(pool);
  auto b = PooledBuffer::acquire(pool);
  ASSERT_TRUE(a && b);
  EXPECT_FALSE(PooledBuffer::acquire(pool).has_value());
  EXPECT_EQ(pool.exhausted_count(), 1u);
  a->reset();
  EXPECT_TRUE(PooledBuffer::acquire(pool).has_value());  // and it goes straight back
  EXPECT_EQ(pool.available(), 1u);
}

TEST(FramePool, RaiiReturnsOnDestructionAndMove) {
  FramePool pool("test", 3, 64);
  {
    auto a = PooledBuffer::acquire(pool);
    ASSERT_TRUE(a);
    PooledBuffer moved = std::move(*a);
    EXPECT_FALSE(*a);
    EXPECT_TRUE(moved);
    EXPECT_EQ(pool.available(), 2u);
  }
  EXPECT_EQ(pool.available(), 3u);
}

TEST(FramePool, SharedBufferFreedByLastOwner) {
  FramePool pool("test", 1, 64);
  auto a = PooledBuffer::acquire(pool);
  ASSERT_TRUE(a);
  PooledBuffer b = a->share();
  EXPECT_EQ(pool.references(a->index()), 2u);
  a->reset();
  EXPECT_EQ(pool.available(), 0u);  // b still holds it
  b.reset();
  EXPECT_EQ(pool.available(), 1u);
}

TEST(FramePool, ReleaseThroughIndexRoundTrip) {
  FramePool pool("test", 2, 64);
  auto a = PooledBuffer::acquire(pool);
  a->meta().frame_id = 42;
  const auto idx = a->release();  // travels as an index
  EXPECT_EQ(pool.available(), 1u);
  PooledBuffer back(pool, idx);
  EXPECT_EQ(back.meta().frame_id, 42u);
  back.reset();
  EXPECT_EQ(pool.available(), 2u);
}

// Many threads hammer acquire/release; every buffer is held by at most one thread at a time (checked with a
// per-buffer owner flag) and none is lost. Run under TSan in CI.
TEST(FramePool, ConcurrentAcquireReleaseKeepsOwnershipExclusive) {
  constexpr std::uint32_t kBuffers = 8;
  FramePool pool("test", kBuffers, 64);
  std::vector<std::atomic<int>> owner(kBuffers);
  std::atomic<bool> violation{false};
  auto worker = [&](int id) {
    for (int i = 0; i < 100000; ++i) {
      auto idx = pool.acquire();
      if (!idx) continue;
      int expected = 0;
      if (!owner[*idx].compare_exchange_strong(expected, id)) violation = true;
      owner[*idx].store(0);
      pool.release(*idx);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t <= 4; ++t) threads.emplace_back(worker, t);
  for (auto& t : threads) t.join();
  EXPECT_FALSE(violation.load());
  EXPECT_EQ(pool.available(), kBuffers);
  // Every buffer is still reachable exactly once.
  std::set<FramePool::Index> all;
  while (auto idx = pool.acquire()) all.insert(*idx);
  EXPECT_EQ(all.size(), kBuffers);
}

}  // namespace
}  // namespace rangesift
