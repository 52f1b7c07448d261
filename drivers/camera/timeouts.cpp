#include "camera/timeouts.hpp"

#include <algorithm>
#include <string>

namespace rangesift::camera {
namespace {

Nanos seconds_to_ns(double s) { return static_cast<Nanos>(s * 1e9); }

}  // namespace

Result<Nanos> derive_frame_timeout(std::string_view camera, const Settings& settings, double camera_fps,
                                   const TimeoutPolicy& policy) {
  if (settings.frame_timeout_ns > 0) return settings.frame_timeout_ns;
  if (settings.frame_timeout_ns < 0)
    return fail(Errc::invalid_argument,
                std::string(camera) + ": frame_timeout " + std::to_string(settings.frame_timeout_ns) + " ns < 0");
  const double fps = settings.fps > 0 ? settings.fps : camera_fps;
  const Nanos exposure = settings.exposure_us > 0 ? static_cast<Nanos>(settings.exposure_us * 1e3) : 0;
  const Nanos fixed = exposure + std::max<Nanos>(policy.transfer_ns, 0);
  Nanos t = 0;
  switch (settings.trigger) {
    case TriggerMode::free_run:
      if (!(fps > 0))
        return fail(Errc::invalid_argument,
                    std::string(camera) + ": cannot derive a frame timeout: no fps set and the camera reports none");
      t = seconds_to_ns(policy.periods / fps) + fixed;
      break;
    case TriggerMode::hardware:
      if (!(settings.fps > 0))
        return fail(Errc::invalid_argument, std::string(camera) +
                                                ": trigger = hardware needs fps (the expected trigger rate) or "
                                                "frame_timeout_ms");
      t = seconds_to_ns(policy.periods / settings.fps) + fixed;
      break;
    case TriggerMode::software: {
      const Nanos period = fps > 0 ? seconds_to_ns(1.0 / fps) : 0;
      if (fixed + period == 0)
        return fail(Errc::invalid_argument,
                    std::string(camera) + ": trigger = software needs exposure_us, fps or frame_timeout_ms");
      t = static_cast<Nanos>(policy.software_margin * static_cast<double>(fixed + period));
      break;
    }
  }
  return std::max(t, policy.floor_ns);
}

}  // namespace rangesift::camera
