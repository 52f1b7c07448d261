#include "ipc/arrival_anticipator.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "ipc/freshest_ring.hpp"
#include "ipc/spsc_ring.hpp"

namespace rangesift::ipc {
namespace {

constexpr Nanos kMs = 1'000'000;

TEST(ArrivalAnticipator, DisabledOrUnlearntNeverSpins) {
  ArrivalAnticipator off;
  off.on_arrival(10 * kMs);
  off.on_arrival(30 * kMs);
  EXPECT_FALSE(off.enabled());
  EXPECT_EQ(off.spin_from(31 * kMs), ArrivalAnticipator::kNever);

  ArrivalAnticipator on(kMs / 4);
  EXPECT_EQ(on.spin_from(0), ArrivalAnticipator::kNever);
  on.on_arrival(10 * kMs);
  EXPECT_EQ(on.spin_from(11 * kMs), ArrivalAnticipator::kNever);  // one arrival gives no period yet
}

TEST(ArrivalAnticipator, WindowOpensBeforeTheNextExpectedArrival) {
  ArrivalAnticipator a(kMs / 4);
  a.on_arrival(100 * kMs);
  a.on_arrival(120 * kMs);  // 50 fps
  EXPECT_EQ(a.period(), 20 * kMs);
  EXPECT_EQ(a.spin_from(121 * kMs), 140 * kMs - kMs / 4);
  EXPECT_EQ(a.spin_until(a.spin_from(121 * kMs)), 140 * kMs + kMs / 4);
}

TEST(ArrivalAnticipator, JitterIsSmoothedAndOutliersDoNotMoveThePeriod) {
  ArrivalAnticipator a(kMs / 4);
  Nanos t = 0;
  a.on_arrival(t += 20 * kMs);
  a.on_arrival(t += 20 * kMs);
  a.on_arrival(t += 21 * kMs);  // jitter: moves the estimate by 1/8 of the error
  EXPECT_EQ(a.period(), 20 * kMs + kMs / 8);
  const Nanos p = a.period();
  a.on_arrival(t += 60 * kMs);  // two dropped frames: an outlier, not a new rate
  EXPECT_EQ(a.period(), p);
}

TEST(ArrivalAnticipator, ARealRateChangeIsLearntAfterAFewIntervals) {
  ArrivalAnticipator a(kMs / 4);
  Nanos t = 0;
  for (int i = 0; i < 5; ++i) a.on_arrival(t += 20 * kMs);
  for (int i = 0; i < 4; ++i) a.on_arrival(t += 100 * kMs);  // camera reconfigured to 10 fps
  EXPECT_EQ(a.period(), 100 * kMs);
}

TEST(ArrivalAnticipator, AMissedWindowMovesToTheNextPeriod) {
  ArrivalAnticipator a(kMs);
  a.on_arrival(0 + 1);
  a.on_arrival(20 * kMs + 1);
  // Expected at 40 ms; at 41 ms (end of its window) nothing came: the next window is around 60 ms.
  EXPECT_EQ(a.spin_from(41 * kMs + 1), 59 * kMs + 1);
  EXPECT_EQ(a.spin_from(100 * kMs), 99 * kMs + 1);  // inside the window of the arrival due at 100 ms
}

// With anticipation on, both rings still deliver every item exactly once at a camera-like cadence, including
// across a pause (the spin window passes empty and the consumer goes back to sleep).
template <class Ring, class Push>
void deliver_all_at_cadence(Ring& ring, Push push) {
  ring.anticipate(kMs / 2);
  constexpr int kItems = 60;
  std::atomic<int> received{0};
  std::thread producer([&] {
    Nanos next = monotonic_ns();
    for (int i = 0; i < kItems; ++i) {
      next += (i == 30 ? 40 : 2) * kMs;
      sleep_until_ns(next);
      // One in flight, so a consumer descheduled on a loaded machine never makes the freshest ring evict.
      for (int spins = 0; received.load() < i && spins < 5'000'000; ++spins) std::this_thread::yield();
      push(static_cast<std::uint32_t>(i));
    }
  });
  for (std::uint32_t expected = 0; expected < kItems; ++expected) {
    auto v = ring.pop_wait(5'000 * kMs);
    ASSERT_TRUE(v) << "item " << expected << " never arrived";
    EXPECT_EQ(v->a, expected);
    ++received;
  }
  producer.join();
  EXPECT_EQ(received, kItems);
  EXPECT_FALSE(ring.try_pop());
}

struct Item {
  std::uint32_t a, b;
};

TEST(ArrivalAnticipator, SpscRingDeliversEveryItemWhileAnticipating) {
  SpscRing<Item> ring(4);
  deliver_all_at_cadence(ring, [&](std::uint32_t i) { ASSERT_TRUE(ring.try_push(Item{i, 0})); });
}

TEST(ArrivalAnticipator, FreshestRingDeliversEveryItemWhileAnticipating) {
  FreshestRing<Item> ring(4);
  deliver_all_at_cadence(ring, [&](std::uint32_t i) { EXPECT_FALSE(ring.push(Item{i, 0}).evicted); });
}

}  // namespace
}  // namespace rangesift::ipc
