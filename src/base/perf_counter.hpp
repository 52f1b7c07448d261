#pragma once
// Per-stage performance counters: work time, period between cycles, drops; p50/p99/max over a sliding
// window of the last kWindow cycles. Written by the stage's thread, read by any thread (status, watchdog):
// every cell is a relaxed atomic, so a reader gets a consistent-enough snapshot without locks or allocation.
#include <array>
#include <atomic>
#include <cstdint>

#include "base/clock.hpp"

namespace rangesift {

struct Percentiles {
  Nanos p50 = 0;
  Nanos p99 = 0;
  Nanos max = 0;
  std::uint32_t samples = 0;
};

struct PerfSnapshot {
  Percentiles work;
  Percentiles period;
  std::uint64_t cycles = 0;
  std::uint64_t drops = 0;
  Nanos last_cycle_end_ns = 0;  // heartbeat: when the stage last finished a cycle (0 = never)
  double fps = 0.0;             // from the median period
};

class PerfCounter {
 public:
  static constexpr std::uint32_t kWindow = 1024;

  // Stage thread: bracket one cycle of work.
  void record(Nanos start_ns, Nanos end_ns) noexcept;
  void add_drops(std::uint64_t n) noexcept { drops_.fetch_add(n, std::memory_order_relaxed); }
  // Marks liveness without work (e.g. a stage that waited and timed out but is healthy).
  void beat(Nanos now_ns) noexcept { heartbeat_ns_.store(now_ns, std::memory_order_relaxed); }

  [[nodiscard]] Nanos heartbeat_ns() const noexcept { return heartbeat_ns_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t cycles() const noexcept { return cycles_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t drops() const noexcept { return drops_.load(std::memory_order_relaxed); }

  // Any thread. Sorts a stack copy of the window: no allocation.
  [[nodiscard]] PerfSnapshot snapshot() const noexcept;

 private:
  std::array<std::atomic<Nanos>, kWindow> work_{};
  std::array<std::atomic<Nanos>, kWindow> period_{};
  std::atomic<std::uint64_t> cycles_{0};
  std::atomic<std::uint64_t> drops_{0};
  std::atomic<Nanos> heartbeat_ns_{0};
  Nanos last_start_ns_ = 0;  // stage thread only
};

// Percentiles of `n` values in `values` (reordered in place). Exposed for tests and benchmarks.
Percentiles percentiles(Nanos* values, std::uint32_t n) noexcept;

}  // namespace rangesift
