#include "camera/factory.hpp"

#include <string>

#include "v4l2/v4l2_camera.hpp"
#if RANGESIFT_WITH_ARAVIS
#include "aravis/aravis_camera.hpp"
#endif

namespace rangesift::camera {

Result<std::unique_ptr<Camera>> make_camera(const CameraConfig& config) {
  switch (config.driver) {
    case Driver::v4l2:
      return v4l2::make_v4l2_camera(config);
    case Driver::aravis:
#if RANGESIFT_WITH_ARAVIS
      return aravis::make_aravis_camera(config);
#else
      return fail(Errc::unsupported, "camera '" + config.name + "': driver = \"aravis\" but this build has no Aravis");
#endif
    case Driver::synthetic:
    case Driver::playback:
      break;
  }
  return fail(
      Errc::unsupported,
      "camera '" + config.name + "': synthetic and playback sources are built by the daemon, not the driver factory");
}

}  // namespace rangesift::camera
