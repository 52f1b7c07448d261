#pragma once
// Hardware cameras (v4l2, aravis) come from the drivers' factory; synthetic sources are built by the pipeline.
#include <memory>

#include "base/error.hpp"
#include "camera/camera.hpp"
#include "camera/camera_config.hpp"
#include "record/playback_camera.hpp"

namespace rangesift::daemon {

Result<std::unique_ptr<camera::Camera>> make_camera(const camera::CameraConfig& config);
// Also recordings (driver = "playback"): cameras that play one file share its session, held by `sessions`.
Result<std::unique_ptr<camera::Camera>> make_camera(const camera::CameraConfig& config, std::uint32_t camera_id,
                                                    record::PlaybackSessions& sessions);

}  // namespace rangesift::daemon
