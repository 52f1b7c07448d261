#pragma once
// USB in rangesiftd: a `[[camera]]` with `usb_id` (VID:PID or port path) gets the recovery ladder's last rung
// (usb::UsbResetCamera: rate-limited port reset, then reopen), and its device is watched with libusb hotplug:
// an arrival or removal is posted to the camera's mailbox, so the reopen runs on the camera's own capture thread.
// One libusb context and one event thread for all cameras; none at all when no camera has a usb_id.
#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "base/error.hpp"
#include "camera/camera.hpp"
#include "camera/camera_config.hpp"
#include "daemon/camera_mailbox.hpp"
#include "usb/usb_manager.hpp"

namespace rangesift::daemon {

// The wrapping decision: nullopt for a camera without usb_id; Errc::invalid_argument naming the camera and the
// value for a usb_id that is neither VID:PID nor a port path.
Result<std::optional<camera::usb::UsbMatch>> usb_match_of(const camera::CameraConfig& config);

class UsbWiring {
 public:
  // libusb_init; Errc::io if USB is not usable at all.
  static Result<std::unique_ptr<UsbWiring>> create();
  explicit UsbWiring(std::unique_ptr<camera::usb::UsbManager> manager) noexcept : manager_(std::move(manager)) {}
  ~UsbWiring();
  UsbWiring(const UsbWiring&) = delete;
  UsbWiring& operator=(const UsbWiring&) = delete;

  // `inner` behind the USB reset rung (the wrapper refers to `inner` and to this wiring's manager: both must
  // outlive it).
  std::unique_ptr<camera::Camera> wrap(camera::Camera& inner, const camera::usb::UsbMatch& match);

  // Hotplug for one camera: arrivals and removals of a device matching `match` are posted to `mailbox`.
  // Errc::unsupported where libusb has no hotplug (the recovery ladder's reopen retries still bring it back).
  Status watch(const camera::usb::UsbMatch& match, CameraMailbox& mailbox, std::string camera_name);
  // What a hotplug callback does for a matching device (the seam the tests call directly).
  static void on_hotplug(CameraMailbox& mailbox, const std::string& camera_name,
                         const camera::usb::UsbDeviceInfo& device, bool arrived);

  // The thread that runs libusb's event handling (hotplug callbacks arrive on it). Idempotent.
  void start();
  void stop() noexcept;

  [[nodiscard]] camera::usb::UsbManager& manager() noexcept { return *manager_; }
  [[nodiscard]] std::size_t watches() const noexcept { return watches_.size(); }

 private:
  std::unique_ptr<camera::usb::UsbManager> manager_;
  std::vector<int> watches_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace rangesift::daemon
