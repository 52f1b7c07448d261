#pragma once
// Dequeue timeouts derived per trigger mode from what the camera is set to do, never one hard-coded constant
// (the 2 s default of many SDKs turns a 30 fps stall into 60 lost frames before anyone notices).
#include "base/clock.hpp"
#include "base/error.hpp"
#include "camera/camera.hpp"

namespace rangesift::camera {

struct TimeoutPolicy {
  double periods = 3.0;          // free run / hardware trigger: wait this many frame periods
  Nanos transfer_ns = 0;         // readout + transfer time of one frame (driver's estimate; 0 = unknown)
  double software_margin = 2.0;  // software trigger: (exposure + transfer) times this
  Nanos floor_ns = 0;            // never below this (scheduler jitter on a loaded board; from config)
};

// The timeout for one dequeue: Settings::frame_timeout_ns if set; otherwise
//   free_run:  periods * (1 / fps) + exposure + transfer   (fps = Settings::fps, else `camera_fps` read back)
//   hardware:  periods * (1 / expected trigger rate = fps) + exposure + transfer; no fps -> error (a hardware
//              trigger can legitimately be silent for minutes: the config must say what "late" means)
//   software:  software_margin * (exposure + transfer + one period if known); needs exposure or transfer
// Errors name the camera and the missing setting.
Result<Nanos> derive_frame_timeout(std::string_view camera, const Settings& settings, double camera_fps,
                                   const TimeoutPolicy& policy = {});

}  // namespace rangesift::camera
