#include "daemon/camera_factory.hpp"

namespace rangesift::daemon {

// Until the drivers' factory is merged, only the synthetic source exists (built by the pipeline itself).
Result<std::unique_ptr<camera::Camera>> make_camera(const camera::CameraConfig& config) {
  return fail(Errc::unsupported, "camera \"" + config.name + "\": driver not available in this build (only synthetic)");
}

Result<std::unique_ptr<camera::Camera>> make_camera(const camera::CameraConfig& config, std::uint32_t camera_id,
                                                    record::PlaybackSessions& sessions) {
  if (config.driver == camera::Driver::playback) {
    auto cam = sessions.make_camera(config, camera_id);
    if (!cam) return std::unexpected(cam.error());
    return std::unique_ptr<camera::Camera>(std::move(*cam));
  }
  return make_camera(config);
}

}  // namespace rangesift::daemon
