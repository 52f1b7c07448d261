#include "base/frame.hpp"

namespace rangesift {

std::string_view to_string(PixelFormat f) noexcept {
  switch (f) {
    case PixelFormat::grey8:
      return "grey8";
    case PixelFormat::bgr8:
      return "bgr8";
    case PixelFormat::rgb8:
      return "rgb8";
    case PixelFormat::range_u16:
      return "range_u16";
    case PixelFormat::range_f32:
      return "range_f32";
  }
  return "unknown";
}

int bytes_per_pixel(PixelFormat f) noexcept {
  switch (f) {
    case PixelFormat::grey8:
      return 1;
    case PixelFormat::bgr8:
    case PixelFormat::rgb8:
      return 3;
    case PixelFormat::range_u16:
      return 2;
    case PixelFormat::range_f32:
      return 4;
  }
  return 1;
}

}  // namespace rangesift
