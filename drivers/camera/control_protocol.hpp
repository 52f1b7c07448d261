#pragma once
// Runtime camera parameters over the running daemon's unix control socket (the socket of `daemon.status_socket`):
// one request line in, one reply line out, then the daemon closes the connection.
//
//   request:  "set <camera> <parameter> <value>\n"   e.g. "set range integration_time_us 1500\n"
//             "get <camera> <parameter>\n"
//   reply:    "ok <value read back from the camera>\n" (just "ok\n" after a set on a camera that cannot read back)
//             or "error: <message naming camera/parameter/value>\n"
//
// The daemon hands the request to the camera's capture thread, which applies it between two frames (up to 3 s,
// e.g. while the camera is being recovered); the client waits longer than that.
// <camera> is CameraConfig::name, <parameter> is what Camera::set_parameter() takes ("exposure_us", "gain_db",
// "integration_time_us", "amplitude_threshold", or a driver-specific name), <value> a decimal number.
// The daemon side (rangesiftd) answers it by calling set_parameter()/get_parameter() on the named camera.
#include <string>
#include <string_view>

#include "base/error.hpp"

namespace rangesift::camera {

// Builds the request line; Errc::invalid_argument for an empty name/parameter or one with whitespace.
Result<std::string> format_set_request(std::string_view camera, std::string_view parameter, double value);
Result<std::string> format_get_request(std::string_view camera, std::string_view parameter);

// Parsed request (daemon side).
struct SetRequest {
  std::string camera;
  std::string parameter;
  double value = 0;
};
// Errc::bad_input naming what is wrong with the line (no trailing newline expected).
Result<SetRequest> parse_set_request(std::string_view line);

// Client: connects to `socket_path`, sends `request`, reads the reply until the daemon closes it or `timeout_ms`.
// Errc::io naming the path when the daemon is not running.
Result<std::string> control_request(const std::string& socket_path, std::string_view request, int timeout_ms = 5000);

}  // namespace rangesift::camera
