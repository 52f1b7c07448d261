#pragma once
// What a frame is, independent of where its pixels live. Queues carry small tokens; this metadata lives
// beside the pixels in the pool (openpilot VisionIPC style: {buffer index, frame id, timestamps}).
#include <cstdint>
#include <string_view>

#include "base/clock.hpp"

namespace rangesift {

enum class PixelFormat : std::uint8_t {
  grey8,      // 8-bit luminance
  bgr8,       // 8-bit B,G,R interleaved (OpenCV's order)
  rgb8,       // 8-bit R,G,B interleaved
  range_u16,  // 16-bit range in the camera's unit (see FrameMeta::range_unit_mm)
  range_f32,  // 32-bit float range in metres
};

std::string_view to_string(PixelFormat f) noexcept;
// Bytes per pixel of a format.
int bytes_per_pixel(PixelFormat f) noexcept;

enum class FrameStatus : std::uint8_t { ok, incomplete, corrupt, timeout };

struct FrameMeta {
  std::uint32_t camera_id = 0;
  std::uint64_t frame_id = 0;  // per camera, from the source; gaps are drops
  Nanos t_capture_ns = 0;      // sensor exposure time mapped to CLOCK_MONOTONIC
  Nanos t_dequeue_ns = 0;      // when the driver handed it to us
  PixelFormat format = PixelFormat::grey8;
  FrameStatus status = FrameStatus::ok;
  std::int32_t width = 0;
  std::int32_t height = 0;
  std::int32_t stride = 0;                    // bytes per row
  float range_unit_mm = 1.0f;                 // range_u16 only: millimetres per count
  std::uint16_t range_invalid_high = 0xffff;  // range_u16 only: saturation value meaning "no return"
};

}  // namespace rangesift
