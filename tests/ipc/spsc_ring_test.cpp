#include "ipc/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include "base/clock.hpp"

namespace rangesift::ipc {
namespace {

// Counts live objects so the ring's placement-new / destructor pairing is checked.
struct Counted {
  static inline int live = 0;
  int value;
  explicit Counted(int v) : value(v) { ++live; }
  Counted(Counted&& o) noexcept : value(o.value) { ++live; }
  Counted(const Counted&) = delete;
  ~Counted() { --live; }
};

std::uint64_t fuzz_items() {
  // Millions in a normal build; sanitizer builds set a smaller count through the environment.
  const char* env = std::getenv("RANGESIFT_FUZZ_ITEMS");
  return env ? std::strtoull(env, nullptr, 10) : 2'000'000;
}

TEST(SpscRing, FifoOrderAndCapacity) {
  SpscRing<int> ring(3);
  EXPECT_TRUE(ring.try_push(1));
  EXPECT_TRUE(ring.try_push(2));
  EXPECT_TRUE(ring.try_push(3));
  EXPECT_FALSE(ring.try_push(4));
  EXPECT_EQ(ring.size(), 3u);
  EXPECT_EQ(ring.try_pop(), 1);
  EXPECT_TRUE(ring.try_push(4));
  EXPECT_EQ(ring.try_pop(), 2);
  EXPECT_EQ(ring.try_pop(), 3);
  EXPECT_EQ(ring.try_pop(), 4);
  EXPECT_FALSE(ring.try_pop().has_value());
}

TEST(SpscRing, ConstructsAndDestroysEveryElement) {
  Counted::live = 0;
  {
    SpscRing<Counted> ring(4);
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.try_push(Counted(i)));
    EXPECT_EQ(Counted::live, 4);
    Counted rejected(99);
    EXPECT_FALSE(ring.try_push(rejected));
    EXPECT_EQ(rejected.value, 99);  // not moved from on failure
    {
      auto v = ring.try_pop();
      ASSERT_TRUE(v);
      EXPECT_EQ(v->value, 0);
    }
    EXPECT_EQ(Counted::live, 4);  // 3 in the ring + `rejected`
  }
  EXPECT_EQ(Counted::live, 0);  // the destructor drained the rest
}

TEST(SpscRing, MoveOnlyPayload) {
  SpscRing<std::unique_ptr<std::string>> ring(2);
  EXPECT_TRUE(ring.try_push(std::make_unique<std::string>("frame")));
  auto v = ring.try_pop();
  ASSERT_TRUE(v && *v);
  EXPECT_EQ(**v, "frame");
}

TEST(SpscRing, PopWaitTimesOut) {
  SpscRing<int> ring(2);
  const Nanos t0 = monotonic_ns();
  EXPECT_FALSE(ring.pop_wait(20'000'000).has_value());
  EXPECT_GE(monotonic_ns() - t0, 19'000'000);
}

TEST(SpscRing, PopWaitWakesOnPush) {
  SpscRing<int> ring(2);
  std::thread producer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_TRUE(ring.try_push(7));
  });
  auto v = ring.pop_wait(5'000'000'000);
  producer.join();
  EXPECT_EQ(v, 7);
}

// Lossless: every item arrives exactly once and in order, across threads, with tiny capacity to force
// wrap-around and full/empty races. Run under TSan in CI.
TEST(SpscRing, ThreadedFuzzLosesNothing) {
  const std::uint64_t n = fuzz_items();
  SpscRing<std::uint64_t> ring(7);
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < n;) {
      std::uint64_t v = i;
      if (ring.try_push(v)) ++i;
    }
  });
  std::uint64_t expected = 0;
  bool in_order = true;
  while (expected < n) {
    if (auto v = ring.pop_wait(1'000'000'000)) {
      if (*v != expected) in_order = false;
      ++expected;
    }
  }
  producer.join();
  EXPECT_TRUE(in_order);
  EXPECT_EQ(expected, n);
  EXPECT_FALSE(ring.try_pop().has_value());
}

}  // namespace
}  // namespace rangesift::ipc
