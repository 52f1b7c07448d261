#pragma once
// USB cameras as USB devices (libusb-1.0): find a configured camera by VID:PID or port path, watch for it to
// arrive or leave (the daemon restarts the matching driver), and reset its port as the last step of the recovery
// ladder, rate-limited so a camera that is truly dead is not hammered.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/clock.hpp"
#include "base/error.hpp"

struct libusb_context;

namespace rangesift::camera::usb {

// "046d:0825" (hex VID:PID) or a port path "1-2.3" (bus 1, ports 2 then 3), as in CameraConfig::usb_id.
struct UsbMatch {
  std::optional<std::uint16_t> vid, pid;
  std::optional<std::uint8_t> bus;
  std::vector<std::uint8_t> ports;
  [[nodiscard]] std::string to_string() const;
};
Result<UsbMatch> parse_usb_id(std::string_view text);

struct UsbDeviceInfo {
  std::uint16_t vid = 0, pid = 0;
  std::uint8_t bus = 0, address = 0;
  std::vector<std::uint8_t> ports;
  [[nodiscard]] std::string port_path() const;  // "1-2.3"
  [[nodiscard]] bool matches(const UsbMatch& m) const;
};

// At most `burst` resets per `window`, and never two within `min_interval` (a UVC camera needs seconds to
// re-enumerate; resetting again before it is back only makes it worse). Plain logic, tested on its own.
class ResetLimiter {
 public:
  ResetLimiter(Nanos min_interval, Nanos window, std::uint32_t burst) noexcept
      : min_interval_(min_interval), window_(window), burst_(burst) {}
  // True if a reset may happen at `now` (and records it).
  bool allow(Nanos now) noexcept;
  [[nodiscard]] std::uint64_t refused() const noexcept { return refused_; }

 private:
  Nanos min_interval_, window_;
  std::uint32_t burst_;
  Nanos last_ = -1, window_start_ = -1;
  std::uint32_t in_window_ = 0;
  std::uint64_t refused_ = 0;
};

class UsbManager {
 public:
  using HotplugFn = std::function<void(const UsbDeviceInfo& device, bool arrived)>;

  // libusb_init; Errc::io (naming the libusb error) if USB is not usable at all.
  static Result<std::unique_ptr<UsbManager>> create(ResetLimiter limiter = {ms_to_ns(5000), ms_to_ns(60000), 3});
  ~UsbManager();
  UsbManager(const UsbManager&) = delete;
  UsbManager& operator=(const UsbManager&) = delete;

  [[nodiscard]] bool hotplug_supported() const noexcept;
  Result<std::vector<UsbDeviceInfo>> list() const;
  // The one connected device matching `m`: Errc::not_found if none, Errc::invalid_argument if several match.
  Result<UsbDeviceInfo> find(const UsbMatch& m) const;

  // Calls `fn` on arrival/removal of a matching device (from handle_events()); returns a handle for unwatch().
  // Errc::unsupported where libusb has no hotplug (the daemon then polls find()).
  Result<int> watch(const UsbMatch& m, HotplugFn fn);
  void unwatch(int handle);
  // Runs libusb's event handling for up to `timeout_ns` (the daemon's USB thread loops on this).
  Status handle_events(Nanos timeout_ns);

  // libusb_reset_device on the matching device, rate-limited (Errc::busy when refused).
  Status reset(const UsbMatch& m);

 private:
  UsbManager(libusb_context* ctx, ResetLimiter limiter);
  struct Watch;
  libusb_context* ctx_;
  ResetLimiter limiter_;
  std::mutex mutex_;
  std::map<int, std::unique_ptr<Watch>> watches_;
};

}  // namespace rangesift::camera::usb
