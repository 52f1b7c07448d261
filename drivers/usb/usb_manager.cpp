#include "usb/usb_manager.hpp"

#include <libusb.h>

#include <charconv>
#include <cstdio>

#include "base/log.hpp"

namespace rangesift::camera::usb {
namespace {

std::string usb_error(int code) { return std::string(libusb_error_name(code)) + " (" + libusb_strerror(code) + ")"; }

UsbDeviceInfo describe(libusb_device* dev) {
  UsbDeviceInfo info;
  libusb_device_descriptor d{};
  if (libusb_get_device_descriptor(dev, &d) == 0) {
    info.vid = d.idVendor;
    info.pid = d.idProduct;
  }
  info.bus = libusb_get_bus_number(dev);
  info.address = libusb_get_device_address(dev);
  std::uint8_t ports[8];
  const int n = libusb_get_port_numbers(dev, ports, sizeof ports);
  if (n > 0) info.ports.assign(ports, ports + n);
  return info;
}

template <class T>
bool parse_number(std::string_view s, int base, T& out) {
  unsigned long v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v, base);
  if (ec != std::errc() || p != s.data() + s.size() || s.empty() || v > static_cast<unsigned long>(T(~T(0))))
    return false;
  out = static_cast<T>(v);
  return true;
}

}  // namespace

std::string UsbMatch::to_string() const {
  char buf[16];
  if (vid && pid) {
    std::snprintf(buf, sizeof buf, "%04x:%04x", *vid, *pid);
    return buf;
  }
  UsbDeviceInfo d;
  d.bus = bus.value_or(0);
  d.ports = ports;
  return d.port_path();
}

Result<UsbMatch> parse_usb_id(std::string_view text) {
  UsbMatch m;
  const auto bad = [&](const char* why) {
    return fail(Errc::invalid_argument, "usb_id \"" + std::string(text) + "\": " + why +
                                            " (expected VID:PID in hex, e.g. 046d:0825, or a port path, e.g. 1-2.3)");
  };
  if (auto colon = text.find(':'); colon != std::string_view::npos) {
    std::uint16_t v = 0, p = 0;
    if (!parse_number(text.substr(0, colon), 16, v) || !parse_number(text.substr(colon + 1), 16, p))
      return bad("VID and PID must be 1-4 hex digits");
    m.vid = v;
    m.pid = p;
    return m;
  }
  const auto dash = text.find('-');
  if (dash == std::string_view::npos) return bad("neither VID:PID nor bus-port");
  std::uint8_t b = 0;
  if (!parse_number(text.substr(0, dash), 10, b)) return bad("bus must be a number");
  m.bus = b;
  std::string_view rest = text.substr(dash + 1);
  while (true) {
    const auto dot = rest.find('.');
    std::uint8_t port = 0;
    if (!parse_number(rest.substr(0, dot), 10, port)) return bad("ports must be numbers separated by '.'");
    m.ports.push_back(port);
    if (dot == std::string_view::npos) break;
    rest = rest.substr(dot + 1);
  }
  if (m.ports.size() > 7) return bad("more than 7 ports");
  return m;
}

std::string UsbDeviceInfo::port_path() const {
  std::string s = std::to_string(bus);
  s.push_back('-');
  for (std::size_t i = 0; i < ports.size(); ++i) {
    if (i) s.push_back('.');
    s.append(std::to_string(ports[i]));
  }
  return s;
}

bool UsbDeviceInfo::matches(const UsbMatch& m) const {
  if (m.vid && (*m.vid != vid || !m.pid || *m.pid != pid)) return false;
  if (m.bus && (*m.bus != bus || m.ports != ports)) return false;
  return m.vid || m.bus;
}

bool ResetLimiter::allow(Nanos now) noexcept {
  if (last_ >= 0 && now - last_ < min_interval_) {
    ++refused_;
    return false;
  }
  if (window_start_ < 0 || now - window_start_ >= window_) {
    window_start_ = now;
    in_window_ = 0;
  }
  if (in_window_ >= burst_) {
    ++refused_;
    return false;
  }
  ++in_window_;
  last_ = now;
  return true;
}

struct UsbManager::Watch {
  UsbMatch match;
  HotplugFn fn;
  libusb_hotplug_callback_handle handle = 0;
};

UsbManager::UsbManager(libusb_context* ctx, ResetLimiter limiter) : ctx_(ctx), limiter_(limiter) {}

Result<std::unique_ptr<UsbManager>> UsbManager::create(ResetLimiter limiter) {
  libusb_context* ctx = nullptr;
  const int r = libusb_init(&ctx);
  if (r != 0) return fail(Errc::io, "libusb_init: " + usb_error(r));
  return std::unique_ptr<UsbManager>(new UsbManager(ctx, limiter));
}

UsbManager::~UsbManager() {
  {
    std::lock_guard lock(mutex_);
    for (auto& [id, w] : watches_) libusb_hotplug_deregister_callback(ctx_, w->handle);
    watches_.clear();
  }
  libusb_exit(ctx_);
}

bool UsbManager::hotplug_supported() const noexcept { return libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG) != 0; }

Result<std::vector<UsbDeviceInfo>> UsbManager::list() const {
  libusb_device** devices = nullptr;
  const ssize_t n = libusb_get_device_list(ctx_, &devices);
  if (n < 0) return fail(Errc::io, "libusb_get_device_list: " + usb_error(static_cast<int>(n)));
  std::vector<UsbDeviceInfo> out;
  for (ssize_t i = 0; i < n; ++i) out.push_back(describe(devices[i]));
  libusb_free_device_list(devices, 1);
  return out;
}

Result<UsbDeviceInfo> UsbManager::find(const UsbMatch& m) const {
  auto all = list();
  if (!all) return std::unexpected(all.error());
  std::optional<UsbDeviceInfo> found;
  for (const auto& d : *all) {
    if (!d.matches(m)) continue;
    if (found)
      return fail(Errc::invalid_argument, "usb_id " + m.to_string() + " matches several devices (" +
                                              found->port_path() + ", " + d.port_path() + "): use the port path");
    found = d;
  }
  if (!found) return fail(Errc::not_found, "no USB device " + m.to_string() + " connected");
  return *found;
}

Result<int> UsbManager::watch(const UsbMatch& m, HotplugFn fn) {
  if (!hotplug_supported()) return fail(Errc::unsupported, "libusb has no hotplug support here");
  auto w = std::make_unique<Watch>();
  w->match = m;
  w->fn = std::move(fn);
  auto cb = [](libusb_context*, libusb_device* dev, libusb_hotplug_event event, void* user) -> int {
    auto* self = static_cast<Watch*>(user);
    const UsbDeviceInfo info = describe(dev);
    if (info.matches(self->match)) self->fn(info, event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED);
    return 0;  // stay registered
  };
  // VID/PID filter in libusb where we can; port paths are filtered in the callback.
  const int vid = m.vid ? *m.vid : LIBUSB_HOTPLUG_MATCH_ANY;
  const int pid = m.pid ? *m.pid : LIBUSB_HOTPLUG_MATCH_ANY;
  const int r = libusb_hotplug_register_callback(
      ctx_, static_cast<libusb_hotplug_event>(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED | LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT),
      LIBUSB_HOTPLUG_NO_FLAGS, vid, pid, LIBUSB_HOTPLUG_MATCH_ANY, cb, w.get(), &w->handle);
  if (r != 0) return fail(Errc::io, "libusb_hotplug_register_callback(" + m.to_string() + "): " + usb_error(r));
  std::lock_guard lock(mutex_);
  const int id = w->handle;
  watches_[id] = std::move(w);
  return id;
}

void UsbManager::unwatch(int handle) {
  std::lock_guard lock(mutex_);
  if (auto it = watches_.find(handle); it != watches_.end()) {
    libusb_hotplug_deregister_callback(ctx_, it->second->handle);
    watches_.erase(it);
  }
}

Status UsbManager::handle_events(Nanos timeout_ns) {
  timeval tv{static_cast<time_t>(timeout_ns / 1'000'000'000),
             static_cast<suseconds_t>((timeout_ns % 1'000'000'000) / 1000)};
  const int r = libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
  if (r != 0 && r != LIBUSB_ERROR_INTERRUPTED) return fail(Errc::io, "libusb_handle_events: " + usb_error(r));
  return {};
}

Status UsbManager::reset(const UsbMatch& m) {
  auto info = find(m);
  if (!info) return std::unexpected(info.error());
  if (!limiter_.allow(monotonic_ns()))
    return fail(Errc::busy, "USB reset of " + m.to_string() + " refused: rate limit (" +
                                std::to_string(limiter_.refused()) + " refused so far)");
  libusb_device** devices = nullptr;
  const ssize_t n = libusb_get_device_list(ctx_, &devices);
  Status result = fail(Errc::not_found, "USB device " + m.to_string() + " left before the reset");
  for (ssize_t i = 0; i < n; ++i) {
    if (!describe(devices[i]).matches(m)) continue;
    libusb_device_handle* h = nullptr;
    int r = libusb_open(devices[i], &h);
    if (r != 0) {
      result = fail(Errc::io, "libusb_open(" + m.to_string() + "): " + usb_error(r));
      break;
    }
    r = libusb_reset_device(h);
    libusb_close(h);
    // NOT_FOUND after a reset means the device re-enumerated: the reset worked, the driver must reopen.
    result = (r == 0 || r == LIBUSB_ERROR_NOT_FOUND)
                 ? Status{}
                 : Status(fail(Errc::io, "libusb_reset_device(" + m.to_string() + "): " + usb_error(r)));
    RS_LOG(warning, "camera", "USB reset of %s (%s): %s", m.to_string().c_str(), info->port_path().c_str(),
           result ? "done" : result.error().message().c_str());
    break;
  }
  if (n >= 0) libusb_free_device_list(devices, 1);
  return result;
}

}  // namespace rangesift::camera::usb
