#include "base/clock.hpp"

#include <cerrno>

namespace rangesift {

void sleep_until_ns(Nanos deadline) noexcept {
  timespec ts{};
  ts.tv_sec = deadline / 1'000'000'000;
  ts.tv_nsec = deadline % 1'000'000'000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace rangesift
