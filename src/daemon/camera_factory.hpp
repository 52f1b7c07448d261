#pragma once
// Hardware cameras (v4l2, aravis) come from the drivers' factory; synthetic sources are built by the pipeline.
#include <memory>

#include "base/error.hpp"
#include "camera/camera.hpp"
#include "camera/camera_config.hpp"

namespace rangesift::daemon {

Result<std::unique_ptr<camera::Camera>> make_camera(const camera::CameraConfig& config);

}  // namespace rangesift::daemon
