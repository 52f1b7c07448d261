#pragma once
// Polls `pred` every 20 ms until it holds or `timeout_ms` passes; the last answer is the result. For tests that wait
// on another process (a daemon, a worker) to reach a state.
#include <chrono>
#include <thread>

#include "base/clock.hpp"

namespace rangesift::test {

template <class Pred>
bool eventually(Pred pred, int timeout_ms) {
  const Nanos end = monotonic_ns() + static_cast<Nanos>(timeout_ms) * 1'000'000;
  while (monotonic_ns() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return pred();
}

}  // namespace rangesift::test
