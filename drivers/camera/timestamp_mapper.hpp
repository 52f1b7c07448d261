#pragma once
// Maps a camera's own timestamps (device ticks in ns, unknown epoch, slightly different rate) onto CLOCK_MONOTONIC.
// Every frame gives one sample: dequeue_mono - camera_ts = true offset + transfer latency (>= 0), so the smallest
// sample is the best offset estimate. The estimate may creep upward by `max_drift_ppm` of elapsed time, which
// tracks a camera clock running slower than ours without being pulled up by one late frame.
#include <cstdint>

#include "base/clock.hpp"

namespace rangesift::camera {

class TimestampMapper {
 public:
  explicit TimestampMapper(double max_drift_ppm = 200.0) noexcept : drift_ppm_(max_drift_ppm) {}

  // One frame: camera timestamp and the monotonic time it was dequeued. Returns the capture time on
  // CLOCK_MONOTONIC (never later than `dequeue_mono_ns`).
  Nanos map(Nanos camera_ns, Nanos dequeue_mono_ns) noexcept;
  // A new epoch (device reopened, camera rebooted, timestamp went backwards).
  void reset() noexcept { valid_ = false; }
  [[nodiscard]] bool valid() const noexcept { return valid_; }
  [[nodiscard]] Nanos offset_ns() const noexcept { return offset_; }

 private:
  double drift_ppm_;
  bool valid_ = false;
  Nanos offset_ = 0;
  Nanos last_camera_ = 0;
  Nanos last_mono_ = 0;
};

}  // namespace rangesift::camera
