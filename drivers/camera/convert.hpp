#pragma once
// Wire-format -> pipeline-format conversion shared by every driver: the driver hands over what the camera sent
// (a WireFrame borrowed from its own buffer) and gets it written into a pool buffer as Settings::format, with the
// geometry part of FrameMeta filled. Colour conversions use OpenCV imgproc (SIMD, no allocation: output goes
// straight into the pool buffer).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "base/error.hpp"
#include "base/frame.hpp"
#include "base/pool.hpp"

namespace rangesift::camera {

enum class WireFormat : std::uint8_t {
  grey8,      // V4L2 GREY, GenICam Mono8
  rgb8,       // V4L2 RGB24, GenICam RGB8
  bgr8,       // V4L2 BGR24, GenICam BGR8
  yuyv,       // V4L2 YUYV (YUV 4:2:2, Y0 U Y1 V)
  uyvy,       // V4L2 UYVY
  bayer_rg8,  // GenICam BayerRG8 / V4L2 SRGGB8: first row R G R G ...
  bayer_bg8,
  bayer_gb8,
  bayer_gr8,
  u16,    // little-endian 16-bit: V4L2 Z16/Y16, GenICam Mono16 / Coord3D_C16
  mjpeg,  // V4L2 MJPEG: not decoded (see drivers/v4l2/README.md)
};

std::string_view to_string(WireFormat f) noexcept;
// Bytes per pixel on the wire (yuyv/uyvy: 2; mjpeg: 0 = variable).
int wire_bytes_per_pixel(WireFormat f) noexcept;

struct WireFrame {
  WireFormat format = WireFormat::grey8;
  const std::byte* data = nullptr;
  std::size_t bytes = 0;
  std::int32_t width = 0;
  std::int32_t height = 0;
  std::int32_t stride = 0;  // bytes per row; 0 = packed
};

// How 16-bit range counts become millimetres: mm = raw * unit_mm + offset_mm (GenICam Scan3dCoordinateScale /
// Scan3dCoordinateOffset, or the config's range_unit_mm). `invalid_high` (and 0) mean "no return".
struct RangeScale {
  double unit_mm = 1.0;
  double offset_mm = 0.0;
  std::uint16_t invalid_high = 0xffff;
};

// Which pipeline formats a wire format can become (colour -> bgr8/grey8/rgb8, u16 -> range_u16/range_f32).
bool convertible(WireFormat from, PixelFormat to) noexcept;

// Converts `in` into `out` (a pool buffer) as `to`; fills meta width/height/stride/format and, for range formats,
// range_unit_mm / range_invalid_high. Nothing is allocated. Errors: unsupported pair, short input, buffer too small.
//   range_u16: counts are kept (pixel-exact) and meta.range_unit_mm = unit_mm when offset_mm == 0; with an offset,
//              counts are re-based (raw + offset_mm / unit_mm, rounded) so the unit stays unit_mm.
//   range_f32: metres; invalid pixels become 0.
Status convert_frame(const WireFrame& in, PixelFormat to, const RangeScale& scale, PooledBuffer& out);

}  // namespace rangesift::camera
