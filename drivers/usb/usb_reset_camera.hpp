#pragma once
// Gives any driver the ladder's last rung: recover(usb_reset) resets the camera's USB port through the
// UsbManager (rate-limited) and then reopens the wrapped driver; every other call goes straight through.
#include <string_view>
#include <utility>

#include "camera/camera.hpp"
#include "usb/usb_manager.hpp"

namespace rangesift::camera::usb {

class UsbResetCamera final : public Camera {
 public:
  UsbResetCamera(Camera& inner, UsbManager& manager, UsbMatch match) noexcept
      : inner_(inner), manager_(manager), match_(std::move(match)) {}

  [[nodiscard]] std::string_view name() const noexcept override { return inner_.name(); }
  Status open() override { return inner_.open(); }
  Status configure(const Settings& s) override { return inner_.configure(s); }
  Status start() override { return inner_.start(); }
  Result<PooledBuffer> dequeue(FramePool& pool, Nanos timeout_ns) override { return inner_.dequeue(pool, timeout_ns); }
  Status recover(RecoveryStep step) override;
  Status stop() override { return inner_.stop(); }
  [[nodiscard]] Stats stats() const override;
  Status set_parameter(std::string_view n, double v) override { return inner_.set_parameter(n, v); }
  Result<double> get_parameter(std::string_view n) override { return inner_.get_parameter(n); }
  [[nodiscard]] std::uint64_t usb_resets() const noexcept { return resets_; }

 private:
  Camera& inner_;
  UsbManager& manager_;
  UsbMatch match_;
  std::uint64_t resets_ = 0;
};

}  // namespace rangesift::camera::usb
