#pragma once
// Builds the driver a `[[camera]]` table asks for. Covers the hardware drivers (v4l2, aravis); synthetic and
// playback sources belong to the daemon, which builds those itself and calls this for the rest.
#include <memory>

#include "base/error.hpp"
#include "camera/camera.hpp"
#include "camera/camera_config.hpp"

namespace rangesift::camera {

// Errc::unsupported for synthetic/playback, or for aravis in a build without RANGESIFT_WITH_ARAVIS;
// Errc::invalid_argument (naming the camera and field) for a config the driver rejects.
Result<std::unique_ptr<Camera>> make_camera(const CameraConfig& config);

}  // namespace rangesift::camera
