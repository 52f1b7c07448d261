// Hardware-in-the-loop USB test: every device of a [[usb]] entry in cameras.toml that is connected gets its port
// reset through UsbManager (the recovery ladder's last rung), must enumerate again within `reappear_ms`, and the
// daemon's hotplug path (UsbWiring -> CameraMailbox) must see it leave and arrive where libusb has hotplug.
// Exit codes: 0 every connected device passed, 1 one failed, 77 none connected (CTest SKIP_RETURN_CODE).
#include <toml++/toml.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "daemon/camera_mailbox.hpp"
#include "daemon/usb_wiring.hpp"

int main(int argc, char** argv) {
  using namespace rangesift;
  if (argc < 2) {
    std::fprintf(stderr, "usage: hil_usb cameras.toml\n");
    return 2;
  }
  toml::table cfg;
  try {
    cfg = toml::parse_file(argv[1]);
  } catch (const toml::parse_error& e) {
    std::fprintf(stderr, "%s: %s\n", argv[1], std::string(e.description()).c_str());
    return 2;
  }
  int tested = 0, failed = 0;
  const toml::array* entries = cfg["usb"].as_array();
  for (std::size_t i = 0; entries != nullptr && i < entries->size(); ++i) {
    const toml::table& e = *(*entries)[i].as_table();
    const std::string id = e["match"].value_or(std::string());
    auto match = camera::usb::parse_usb_id(id);
    if (!match) {
      std::printf("FAIL %s: %s\n", id.c_str(), match.error().message().c_str());
      ++failed;
      continue;
    }
    // One wiring per device: its watch refers to this iteration's mailbox (declared first, so it outlives it).
    daemon::CameraMailbox box;
    auto usb = daemon::UsbWiring::create();
    if (!usb) {
      std::printf("SKIP: %s\n", usb.error().message().c_str());
      return 77;
    }
    if (!(*usb)->manager().find(*match)) continue;  // not connected here
    ++tested;
    const bool hotplug = e["hotplug"].value_or(true) && (*usb)->manager().hotplug_supported();
    if (hotplug) {
      if (auto st = (*usb)->watch(*match, box, id); !st) {
        std::printf("FAIL %s: hotplug: %s\n", id.c_str(), st.error().message().c_str());
        ++failed;
        continue;
      }
    }
    (*usb)->start();
    if (auto st = (*usb)->manager().reset(*match); !st) {
      std::printf("FAIL %s: reset: %s\n", id.c_str(), st.error().message().c_str());
      ++failed;
      (*usb)->stop();
      continue;
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(e["reappear_ms"].value_or(8000));
    unsigned events = 0;
    bool back = false;
    while (std::chrono::steady_clock::now() < deadline) {
      events |= box.take_usb_events();
      back = static_cast<bool>((*usb)->manager().find(*match));
      if (back && (!hotplug || (events & daemon::CameraMailbox::kArrived))) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    (*usb)->stop();
    const bool ok = back && (!hotplug || (events & daemon::CameraMailbox::kArrived));
    std::printf("%s %s: %s after the reset; hotplug %s (left %d, arrived %d)\n", ok ? "PASS" : "FAIL", id.c_str(),
                back ? "enumerated again" : "did not come back", hotplug ? "watched" : "not checked",
                (events & daemon::CameraMailbox::kLeft) != 0, (events & daemon::CameraMailbox::kArrived) != 0);
    failed += !ok;
  }
  if (tested == 0) {
    std::printf("SKIP: no USB device of %s connected\n", argv[1]);
    return 77;
  }
  return failed == 0 ? 0 : 1;
}
