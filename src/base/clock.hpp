#pragma once
// All timestamps are CLOCK_MONOTONIC nanoseconds: immune to NTP steps, comparable across threads/processes.
#include <cstdint>
#include <ctime>

namespace rangesift {

using Nanos = std::int64_t;

inline Nanos monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return Nanos{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

inline Nanos thread_cpu_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return Nanos{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

constexpr Nanos ms_to_ns(double ms) noexcept { return static_cast<Nanos>(ms * 1e6); }
constexpr double ns_to_ms(Nanos ns) noexcept { return static_cast<double>(ns) / 1e6; }
constexpr double ns_to_us(Nanos ns) noexcept { return static_cast<double>(ns) / 1e3; }

// Sleeps until an absolute monotonic time (for fixed-rate loops without drift).
void sleep_until_ns(Nanos deadline) noexcept;

}  // namespace rangesift
