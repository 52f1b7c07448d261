#include "ipc/wake_signal.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace rangesift::ipc {
namespace {

TEST(WakeSignal, TimesOutWithoutNotify) {
  WakeSignal s;
  const auto e = s.epoch();
  EXPECT_FALSE(s.wait(e, 5'000'000));
}

TEST(WakeSignal, NotifyBeforeWaitIsNotLost) {
  WakeSignal s;
  const auto e = s.epoch();
  s.notify();
  EXPECT_TRUE(s.wait(e, 1'000'000'000));  // returns at once
}

TEST(WakeSignal, WakesASleeper) {
  WakeSignal s;
  const auto e = s.epoch();
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    s.notify();
  });
  EXPECT_TRUE(s.wait(e, 5'000'000'000));
  t.join();
}

}  // namespace
}  // namespace rangesift::ipc
