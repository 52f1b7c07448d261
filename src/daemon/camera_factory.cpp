#include "daemon/camera_factory.hpp"

namespace rangesift::daemon {

// Until the drivers' factory is merged, only the synthetic source exists (built by the pipeline itself).
Result<std::unique_ptr<camera::Camera>> make_camera(const camera::CameraConfig& config) {
  return fail(Errc::unsupported, "camera \"" + config.name + "\": driver not available in this build (only synthetic)");
}

}  // namespace rangesift::daemon
