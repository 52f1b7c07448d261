#pragma once
// Learns a producer's cadence (a camera at a fixed frame rate) on the consumer side, so the consumer can be
// awake and polling when the next item is due instead of paying the futex wake-up (~100-200 µs on a VM's idle
// core). The consumer sleeps on the futex until `window` before the expected arrival, then spins until the item
// comes or `window` after it. CPU cost: at most 2 * window per period (1-3 % at 50 fps for a 100-300 µs window);
// window 0 disables it. Consumer-owned state: not thread-safe, and it need not be.
#include <cstdint>

#include "base/clock.hpp"

namespace rangesift::ipc {

class ArrivalAnticipator {
 public:
  explicit ArrivalAnticipator(Nanos window_ns = 0) noexcept : window_(window_ns) {}

  [[nodiscard]] bool enabled() const noexcept { return window_ > 0; }
  [[nodiscard]] Nanos window() const noexcept { return window_; }
  // The learnt period, 0 until two consecutive waited-for arrivals were seen.
  [[nodiscard]] Nanos period() const noexcept { return period_; }

  // An item arrived at `now` while the consumer was waiting for it (not a backlog pop).
  void on_arrival(Nanos now) noexcept;
  // When spinning should start for the next expected arrival; kNever while the cadence is unknown. Once `now`
  // has reached the end of the expected window (a late or dropped frame), the window moves to the next period.
  [[nodiscard]] Nanos spin_from(Nanos now) const noexcept;
  // The end of the spin window that starts at `from`.
  [[nodiscard]] Nanos spin_until(Nanos from) const noexcept { return from + 2 * window_; }

  static constexpr Nanos kNever = INT64_MAX;

 private:
  Nanos window_;
  Nanos period_ = 0;
  Nanos last_ = 0;
  int outliers_ = 0;  // consecutive intervals far from period_: after a few, the cadence really changed
};

}  // namespace rangesift::ipc
