#include "daemon/camera_factory.hpp"

#include "camera/factory.hpp"

namespace rangesift::daemon {

// Hardware cameras come from the drivers' factory (v4l2, aravis); synthetic sources are built by the pipeline.
Result<std::unique_ptr<camera::Camera>> make_camera(const camera::CameraConfig& config) {
  return camera::make_camera(config);
}

Result<std::unique_ptr<camera::Camera>> make_camera(const camera::CameraConfig& config, std::uint32_t camera_id,
                                                    record::PlaybackSessions& sessions) {
  if (config.driver == camera::Driver::playback) {
    auto cam = sessions.make_camera(config, camera_id);
    if (!cam) return std::unexpected(cam.error());
    return std::unique_ptr<camera::Camera>(std::move(*cam));
  }
  return daemon::make_camera(config);
}

}  // namespace rangesift::daemon
