#include "base/perf_counter.hpp"

#include <algorithm>
#include <cmath>

namespace rangesift {

Percentiles percentiles(Nanos* values, std::uint32_t n) noexcept {
  Percentiles p;
  p.samples = n;
  if (n == 0) return p;
  auto at = [&](double q) {
    const auto k = static_cast<std::uint32_t>(std::lround(q * static_cast<double>(n - 1)));
    std::nth_element(values, values + k, values + n);
    return values[k];
  };
  p.p50 = at(0.50);
  p.p99 = at(0.99);
  p.max = *std::max_element(values, values + n);
  return p;
}

void PerfCounter::record(Nanos start_ns, Nanos end_ns) noexcept {
  const std::uint64_t c = cycles_.load(std::memory_order_relaxed);
  const std::uint32_t slot = static_cast<std::uint32_t>(c % kWindow);
  work_[slot].store(end_ns - start_ns, std::memory_order_relaxed);
  period_[slot].store(last_start_ns_ == 0 ? 0 : start_ns - last_start_ns_, std::memory_order_relaxed);
  last_start_ns_ = start_ns;
  // Relaxed is enough: readers only need eventually-visible, individually-atomic cells, not ordering between them.
  cycles_.store(c + 1, std::memory_order_relaxed);
  heartbeat_ns_.store(end_ns, std::memory_order_relaxed);
}

PerfSnapshot PerfCounter::snapshot() const noexcept {
  PerfSnapshot s;
  s.cycles = cycles_.load(std::memory_order_relaxed);
  s.drops = drops_.load(std::memory_order_relaxed);
  s.last_cycle_end_ns = heartbeat_ns_.load(std::memory_order_relaxed);
  const auto n = static_cast<std::uint32_t>(std::min<std::uint64_t>(s.cycles, kWindow));
  std::array<Nanos, kWindow> scratch;
  for (std::uint32_t i = 0; i < n; ++i) scratch[i] = work_[i].load(std::memory_order_relaxed);
  s.work = percentiles(scratch.data(), n);
  std::uint32_t m = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const Nanos p = period_[i].load(std::memory_order_relaxed);
    if (p > 0) scratch[m++] = p;
  }
  s.period = percentiles(scratch.data(), m);
  s.fps = s.period.p50 > 0 ? 1e9 / static_cast<double>(s.period.p50) : 0.0;
  return s;
}

}  // namespace rangesift
