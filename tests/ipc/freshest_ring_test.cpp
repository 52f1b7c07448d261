#include "ipc/freshest_ring.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <thread>
#include <vector>

#include "base/pool.hpp"

namespace rangesift::ipc {
namespace {

std::uint64_t fuzz_items() {
  const char* env = std::getenv("RANGESIFT_FUZZ_ITEMS");
  return env ? std::strtoull(env, nullptr, 10) : 2'000'000;
}

TEST(FreshestRing, EvictsOldestWhenFull) {
  FreshestRing<std::uint64_t> ring(3);
  EXPECT_FALSE(ring.push(1).evicted);
  EXPECT_FALSE(ring.push(2).evicted);
  EXPECT_FALSE(ring.push(3).evicted);
  auto r = ring.push(4);
  ASSERT_TRUE(r.evicted);
  EXPECT_EQ(*r.evicted, 1u);
  EXPECT_EQ(ring.drops(), 1u);
  EXPECT_EQ(ring.try_pop(), 2u);
  EXPECT_EQ(ring.try_pop(), 3u);
  EXPECT_EQ(ring.try_pop(), 4u);
  EXPECT_FALSE(ring.try_pop());
}

TEST(FreshestRing, DepthOneAlwaysHoldsTheNewest) {
  FreshestRing<std::uint64_t> ring(1);
  for (std::uint64_t i = 0; i < 10; ++i) ring.push(i);
  EXPECT_EQ(ring.drops(), 9u);
  EXPECT_EQ(ring.try_pop(), 9u);
}

struct Token {
  std::uint32_t index;
  std::uint32_t seq;
};

// The product's use: pool buffers travel as tokens; evicted ones go straight back to the pool. Across
// threads, with a slow consumer, no buffer may leak: at the end the pool is full again, and the consumer
// saw strictly increasing sequence numbers (freshest-frame order). Run under TSan in CI.
TEST(FreshestRing, ThreadedFuzzLeaksNoPoolBuffer) {
  const std::uint64_t n = fuzz_items() / 4;
  FramePool pool("fuzz", 8, 64);
  FreshestRing<Token> ring(4);
  std::atomic<bool> done{false};
  std::uint64_t produced = 0, pool_empty = 0;
  std::thread producer([&] {
    for (std::uint32_t seq = 1; seq <= n; ++seq) {
      auto idx = pool.acquire();
      if (!idx) {
        ++pool_empty;  // the consumer holds a buffer and 4 are queued: can happen briefly
        continue;
      }
      pool.meta(*idx).frame_id = seq;
      auto r = ring.push(Token{*idx, seq});
      if (r.evicted) pool.release(r.evicted->index);
      ++produced;
    }
    done = true;
  });
  std::uint32_t last = 0;
  bool increasing = true, meta_matches = true;
  std::uint64_t received = 0;
  for (;;) {
    auto t = ring.pop_wait(10'000'000);
    if (!t) {
      if (done.load() && ring.size() == 0) break;
      continue;
    }
    if (t->seq <= last) increasing = false;
    if (pool.meta(t->index).frame_id != t->seq) meta_matches = false;
    last = t->seq;
    ++received;
    pool.release(t->index);
  }
  producer.join();
  while (auto t = ring.try_pop()) pool.release(t->index);
  EXPECT_TRUE(increasing);
  EXPECT_TRUE(meta_matches);
  EXPECT_EQ(received + ring.drops(), produced);
  EXPECT_EQ(pool.available(), pool.capacity());
}

}  // namespace
}  // namespace rangesift::ipc
