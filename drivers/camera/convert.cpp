#include "camera/convert.hpp"

#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

namespace rangesift::camera {
namespace {

bool is_colour(WireFormat f) { return f != WireFormat::u16 && f != WireFormat::mjpeg; }

int opencv_type(WireFormat f) {
  switch (f) {
    case WireFormat::grey8:
    case WireFormat::bayer_rg8:
    case WireFormat::bayer_bg8:
    case WireFormat::bayer_gb8:
    case WireFormat::bayer_gr8:
      return CV_8UC1;
    case WireFormat::rgb8:
    case WireFormat::bgr8:
      return CV_8UC3;
    case WireFormat::yuyv:
    case WireFormat::uyvy:
      return CV_8UC2;
    case WireFormat::u16:
      return CV_16UC1;
    case WireFormat::mjpeg:
      break;
  }
  return -1;
}

// OpenCV names Bayer patterns after the second row's second and third pixels, so GenICam/V4L2 "RG" (first row
// R G) is OpenCV's "BG". The unit test checks this against a known colour.
int to_bgr_code(WireFormat f) {
  switch (f) {
    case WireFormat::grey8:
      return cv::COLOR_GRAY2BGR;
    case WireFormat::rgb8:
      return cv::COLOR_RGB2BGR;
    case WireFormat::yuyv:
      return cv::COLOR_YUV2BGR_YUYV;
    case WireFormat::uyvy:
      return cv::COLOR_YUV2BGR_UYVY;
    case WireFormat::bayer_rg8:
      return cv::COLOR_BayerBG2BGR;
    case WireFormat::bayer_bg8:
      return cv::COLOR_BayerRG2BGR;
    case WireFormat::bayer_gb8:
      return cv::COLOR_BayerGR2BGR;
    case WireFormat::bayer_gr8:
      return cv::COLOR_BayerGB2BGR;
    default:
      return -1;
  }
}

int to_grey_code(WireFormat f) {
  switch (f) {
    case WireFormat::rgb8:
      return cv::COLOR_RGB2GRAY;
    case WireFormat::bgr8:
      return cv::COLOR_BGR2GRAY;
    case WireFormat::yuyv:
      return cv::COLOR_YUV2GRAY_YUYV;
    case WireFormat::uyvy:
      return cv::COLOR_YUV2GRAY_UYVY;
    case WireFormat::bayer_rg8:
      return cv::COLOR_BayerBG2GRAY;
    case WireFormat::bayer_bg8:
      return cv::COLOR_BayerRG2GRAY;
    case WireFormat::bayer_gb8:
      return cv::COLOR_BayerGR2GRAY;
    case WireFormat::bayer_gr8:
      return cv::COLOR_BayerGB2GRAY;
    default:
      return -1;
  }
}

int to_rgb_code(WireFormat f) {
  switch (f) {
    case WireFormat::grey8:
      return cv::COLOR_GRAY2RGB;
    case WireFormat::bgr8:
      return cv::COLOR_BGR2RGB;
    case WireFormat::yuyv:
      return cv::COLOR_YUV2RGB_YUYV;
    case WireFormat::uyvy:
      return cv::COLOR_YUV2RGB_UYVY;
    case WireFormat::bayer_rg8:
      return cv::COLOR_BayerBG2RGB;
    case WireFormat::bayer_bg8:
      return cv::COLOR_BayerRG2RGB;
    case WireFormat::bayer_gb8:
      return cv::COLOR_BayerGR2RGB;
    case WireFormat::bayer_gr8:
      return cv::COLOR_BayerGB2RGB;
    default:
      return -1;
  }
}

void convert_range(const cv::Mat& src, PixelFormat to, const RangeScale& scale, cv::Mat& dst, FrameMeta& meta) {
  const auto invalid = scale.invalid_high;
  if (to == PixelFormat::range_u16) {
    if (scale.offset_mm == 0.0) {
      src.copyTo(dst);
    } else {
      const double shift = std::round(scale.offset_mm / scale.unit_mm);
      for (int y = 0; y < src.rows; ++y) {
        const auto* s = src.ptr<std::uint16_t>(y);
        auto* d = dst.ptr<std::uint16_t>(y);
        for (int x = 0; x < src.cols; ++x) {
          const std::uint16_t v = s[x];
          d[x] = (v == 0 || v == invalid) ? v : cv::saturate_cast<std::uint16_t>(v + shift);
        }
      }
    }
    meta.range_unit_mm = static_cast<float>(scale.unit_mm);
    meta.range_invalid_high = invalid;
    return;
  }
  const double unit_m = scale.unit_mm * 1e-3;
  const double offset_m = scale.offset_mm * 1e-3;
  for (int y = 0; y < src.rows; ++y) {
    const auto* s = src.ptr<std::uint16_t>(y);
    auto* d = dst.ptr<float>(y);
    for (int x = 0; x < src.cols; ++x) {
      const std::uint16_t v = s[x];
      d[x] = (v == 0 || v == invalid) ? 0.0f : static_cast<float>(v * unit_m + offset_m);
    }
  }
  meta.range_unit_mm = 1000.0f;
  meta.range_invalid_high = invalid;
}

}  // namespace

std::string_view to_string(WireFormat f) noexcept {
  switch (f) {
    case WireFormat::grey8:
      return "grey8";
    case WireFormat::rgb8:
      return "rgb8";
    case WireFormat::bgr8:
      return "bgr8";
    case WireFormat::yuyv:
      return "yuyv";
    case WireFormat::uyvy:
      return "uyvy";
    case WireFormat::bayer_rg8:
      return "bayer_rg8";
    case WireFormat::bayer_bg8:
      return "bayer_bg8";
    case WireFormat::bayer_gb8:
      return "bayer_gb8";
    case WireFormat::bayer_gr8:
      return "bayer_gr8";
    case WireFormat::u16:
      return "u16";
    case WireFormat::mjpeg:
      return "mjpeg";
  }
  return "unknown";
}

int wire_bytes_per_pixel(WireFormat f) noexcept {
  const int type = opencv_type(f);
  return type < 0 ? 0 : CV_ELEM_SIZE(type);
}

bool convertible(WireFormat from, PixelFormat to) noexcept {
  if (from == WireFormat::mjpeg) return false;
  const bool range_out = to == PixelFormat::range_u16 || to == PixelFormat::range_f32;
  return is_colour(from) ? !range_out : range_out;
}

Status convert_frame(const WireFrame& in, PixelFormat to, const RangeScale& scale, PooledBuffer& out) {
  if (!convertible(in.format, to))
    return fail(Errc::unsupported, "no conversion from wire format " + std::string(to_string(in.format)) + " to " +
                                       std::string(to_string(to)));
  if (in.width <= 0 || in.height <= 0 || in.data == nullptr)
    return fail(Errc::bad_input, "empty frame " + std::to_string(in.width) + "x" + std::to_string(in.height));
  const int type = opencv_type(in.format);
  const std::size_t packed = static_cast<std::size_t>(in.width) * static_cast<std::size_t>(CV_ELEM_SIZE(type));
  const std::size_t stride = in.stride > 0 ? static_cast<std::size_t>(in.stride) : packed;
  if (stride < packed)
    return fail(Errc::bad_input, "stride " + std::to_string(stride) + " < row size " + std::to_string(packed));
  const std::size_t needed_in = stride * static_cast<std::size_t>(in.height - 1) + packed;
  if (in.bytes < needed_in)
    return fail(Errc::bad_input, "short " + std::string(to_string(in.format)) + " frame: " + std::to_string(in.bytes) +
                                     " bytes, " + std::to_string(in.width) + "x" + std::to_string(in.height) +
                                     " needs " + std::to_string(needed_in));
  if (to == PixelFormat::range_u16 || to == PixelFormat::range_f32) {
    if (!(scale.unit_mm > 0))
      return fail(Errc::invalid_argument, "range unit " + std::to_string(scale.unit_mm) + " mm <= 0");
  }
  if ((in.format == WireFormat::yuyv || in.format == WireFormat::uyvy) && in.width % 2 != 0)
    return fail(Errc::bad_input, "YUV 4:2:2 frame width " + std::to_string(in.width) + " is odd");

  const int out_bpp = bytes_per_pixel(to);
  const std::size_t out_stride = static_cast<std::size_t>(in.width) * static_cast<std::size_t>(out_bpp);
  const std::size_t needed_out = out_stride * static_cast<std::size_t>(in.height);
  auto data = out.data();
  if (data.size() < needed_out)
    return fail(Errc::invalid_argument, "pool '" + (out.pool() ? out.pool()->name() : std::string("?")) +
                                            "' buffer of " + std::to_string(data.size()) + " bytes < frame of " +
                                            std::to_string(needed_out));

  // cv::Mat headers over borrowed memory: no copies, no allocations (OpenCV writes into dst in place because
  // size and type already match).
  const cv::Mat src(in.height, in.width, type, const_cast<std::byte*>(in.data), stride);
  const int dst_type = to == PixelFormat::grey8                               ? CV_8UC1
                       : (to == PixelFormat::bgr8 || to == PixelFormat::rgb8) ? CV_8UC3
                       : to == PixelFormat::range_u16                         ? CV_16UC1
                                                                              : CV_32FC1;
  cv::Mat dst(in.height, in.width, dst_type, data.data(), out_stride);
  FrameMeta& meta = out.meta();

  switch (to) {
    case PixelFormat::bgr8:
      if (in.format == WireFormat::bgr8)
        src.copyTo(dst);
      else
        cv::cvtColor(src, dst, to_bgr_code(in.format));
      break;
    case PixelFormat::rgb8:
      if (in.format == WireFormat::rgb8)
        src.copyTo(dst);
      else
        cv::cvtColor(src, dst, to_rgb_code(in.format));
      break;
    case PixelFormat::grey8:
      if (in.format == WireFormat::grey8)
        src.copyTo(dst);
      else
        cv::cvtColor(src, dst, to_grey_code(in.format));
      break;
    case PixelFormat::range_u16:
    case PixelFormat::range_f32:
      convert_range(src, to, scale, dst, meta);
      break;
  }
  if (dst.data != static_cast<void*>(data.data()))
    return fail(Errc::internal, "conversion reallocated its output");  // would mean a size/type mismatch above
  meta.format = to;
  meta.width = in.width;
  meta.height = in.height;
  meta.stride = static_cast<std::int32_t>(out_stride);
  return {};
}

}  // namespace rangesift::camera
