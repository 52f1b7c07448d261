#include "daemon/usb_wiring.hpp"

#include "base/log.hpp"
#include "base/thread.hpp"
#include "usb/usb_reset_camera.hpp"

namespace rangesift::daemon {

Result<std::optional<camera::usb::UsbMatch>> usb_match_of(const camera::CameraConfig& config) {
  if (config.usb_id.empty()) return std::optional<camera::usb::UsbMatch>{};
  auto m = camera::usb::parse_usb_id(config.usb_id);
  if (!m) return std::unexpected(m.error().context("camera \"" + config.name + "\""));
  return std::optional<camera::usb::UsbMatch>(std::move(*m));
}

Result<std::unique_ptr<UsbWiring>> UsbWiring::create() {
  auto manager = camera::usb::UsbManager::create();
  if (!manager) return std::unexpected(manager.error());
  return std::make_unique<UsbWiring>(std::move(*manager));
}

UsbWiring::~UsbWiring() {
  stop();
  for (int id : watches_) manager_->unwatch(id);
}

std::unique_ptr<camera::Camera> UsbWiring::wrap(camera::Camera& inner, const camera::usb::UsbMatch& match) {
  return std::make_unique<camera::usb::UsbResetCamera>(inner, *manager_, match);
}

Status UsbWiring::watch(const camera::usb::UsbMatch& match, CameraMailbox& mailbox, std::string camera_name) {
  auto id = manager_->watch(
      match, [&mailbox, name = std::move(camera_name)](const camera::usb::UsbDeviceInfo& device, bool arrived) {
        on_hotplug(mailbox, name, device, arrived);
      });
  if (!id) return std::unexpected(id.error());
  watches_.push_back(*id);
  return {};
}

void UsbWiring::on_hotplug(CameraMailbox& mailbox, const std::string& camera_name,
                           const camera::usb::UsbDeviceInfo& device, bool arrived) {
  // Runs on the USB event thread: it only logs and posts; the capture thread does the reopen.
  RS_LOG(notice, "camera", "%s: USB device %04x:%04x at %s %s", camera_name.c_str(), device.vid, device.pid,
         device.port_path().c_str(), arrived ? "arrived: reopening" : "left");
  mailbox.post_usb_event(arrived);
}

void UsbWiring::start() {
  if (thread_.joinable()) return;
  stop_.store(false, std::memory_order_relaxed);
  thread_ = std::thread([this] {
    (void)set_current_thread_name("usb");
    log::RateLimit limit(10'000'000'000, 1);
    while (!stop_.load(std::memory_order_relaxed)) {
      // Bounded: stop() is seen within 100 ms.
      if (auto st = manager_->handle_events(100'000'000); !st && limit.allow())
        RS_LOG(warning, "camera", "USB events: %s", st.error().message().c_str());
    }
  });
}

void UsbWiring::stop() noexcept {
  stop_.store(true, std::memory_order_relaxed);
  if (thread_.joinable()) thread_.join();
}

}  // namespace rangesift::daemon
