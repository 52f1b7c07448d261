#pragma once
// One `[[camera]]` table of the config, parsed by src/config and handed to the driver factory.
// Driver-specific keys that have no field here go to `params` (name -> value) and are validated by the driver.
#include <cstdint>
#include <map>
#include <string>

#include "camera/camera.hpp"

namespace rangesift::camera {

enum class Role : std::uint8_t { colour, range };
enum class Driver : std::uint8_t { synthetic, playback, v4l2, aravis };

struct CameraConfig {
  std::string name;  // unique; used in logs, stats and `rangesift camera set NAME ...`
  Role role = Role::colour;
  Driver driver = Driver::synthetic;
  std::string device;  // v4l2: /dev/videoN; aravis: camera id ("Fake_1", "vendor-model-serial") or serial
  std::string usb_id;  // optional "VID:PID" or port path "1-2.3": libusb hotplug + reset for this camera
  Settings settings;
  double range_unit_mm = 1.0;                  // range cameras: millimetres per count of a 16-bit range frame
  std::uint16_t range_invalid_high = 0xffff;   // range cameras: saturation value = no return
  std::map<std::string, double> params;        // e.g. packet_size, socket_buffer, integration_time_us
  std::map<std::string, std::string> options;  // e.g. pixel_format = "BayerRG8", "Coord3D_C16"
};

}  // namespace rangesift::camera
