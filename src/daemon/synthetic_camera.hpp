#pragma once
// A camera that needs no hardware: renders the synthetic Scene at its own frame rate, with its own clock offset,
// jitter and delivery latency, so the fuser pairs frames of two truly independent streams. A test (or the status
// socket's `stall` command) can make it stop delivering for a while; it comes back only through recover(reopen),
// like a camera that needs a reopen after a fault.
#include <atomic>
#include <memory>
#include <random>
#include <string>

#include "camera/camera.hpp"
#include "camera/camera_config.hpp"
#include "daemon/scene.hpp"

namespace rangesift::daemon {

class SyntheticCamera final : public camera::Camera {
 public:
  SyntheticCamera(camera::CameraConfig config, std::shared_ptr<const Scene> scene);

  [[nodiscard]] std::string_view name() const noexcept override { return config_.name; }
  Status open() override;
  Status configure(const camera::Settings& settings) override;
  Status start() override;
  Result<PooledBuffer> dequeue(FramePool& pool, Nanos timeout_ns) override;
  Status recover(camera::RecoveryStep step) override;
  Status stop() override;
  [[nodiscard]] camera::Stats stats() const override;
  Status set_parameter(std::string_view name, double value) override;

  // Stops delivering frames; recover(reopen) fails until `duration_ns` has passed, then succeeds.
  void stall(Nanos duration_ns) noexcept;
  [[nodiscard]] const Intrinsics& intrinsics() const noexcept { return k_; }
  [[nodiscard]] std::size_t frame_bytes() const noexcept;

 private:
  double param(const char* key, double fallback) const;

  camera::CameraConfig config_;
  std::shared_ptr<const Scene> scene_;
  Intrinsics k_;
  RangeRender range_;
  double colour_noise_ = 2;
  Nanos period_ns_ = 33'333'333;
  Nanos jitter_ns_ = 0;
  Nanos latency_ns_ = 0;
  Nanos next_ns_ = 0;
  std::uint64_t frame_id_ = 0;
  bool streaming_ = false;
  std::mt19937 rng_;
  std::atomic<bool> stalled_{false};
  std::atomic<Nanos> stall_until_ns_{0};
  std::atomic<std::uint64_t> completed_{0}, timeouts_{0}, underruns_{0}, recoveries_{0};
};

}  // namespace rangesift::daemon
