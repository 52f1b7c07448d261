#include "segment/range_decode.hpp"

#include <charconv>
#include <cmath>
#include <opencv2/core.hpp>

namespace rangesift::segment {

Result<RangeUnit> parse_range_unit(std::string_view spec) {
  if (spec == "mm") return RangeUnit{RangeUnit::Kind::counts, 1.0};
  if (spec == "m") return RangeUnit{RangeUnit::Kind::metres, 1.0};
  auto number = [](std::string_view s, double& v) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return r.ec == std::errc{} && r.ptr == s.data() + s.size() && std::isfinite(v) && v > 0;
  };
  for (auto [prefix, kind] : {std::pair{std::string_view("counts:"), RangeUnit::Kind::counts},
                              std::pair{std::string_view("disparity:"), RangeUnit::Kind::disparity}}) {
    if (spec.starts_with(prefix)) {
      double v = 0;
      if (!number(spec.substr(prefix.size()), v)) {
        return fail(Errc::invalid_argument, "range unit '" + std::string(spec) + "': the number after '" +
                                                std::string(prefix) + "' must be > 0");
      }
      return RangeUnit{kind, v};
    }
  }
  return fail(Errc::invalid_argument,
              "range unit '" + std::string(spec) + "' is not one of mm, m, counts:MM_PER_COUNT, disparity:K");
}

Result<DecodedRange> decode_range(const cv::Mat& image, const RangeUnit& unit, bool byteswap) {
  if (image.empty()) return fail(Errc::bad_input, "range image is empty");
  cv::Mat one;
  if (image.channels() == 1) {
    one = image;
  } else {
    cv::extractChannel(image, one, 0);
  }
  if (byteswap) {
    if (one.depth() != CV_16U) return fail(Errc::bad_input, "byte swap needs a 16-bit range image");
    cv::Mat swapped(one.size(), CV_16UC1);
    for (int y = 0; y < one.rows; ++y) {
      for (int x = 0; x < one.cols; ++x) {
        const std::uint16_t v = one.at<std::uint16_t>(y, x);
        swapped.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>((v >> 8) | (v << 8));
      }
    }
    one = swapped;
  }
  DecodedRange out;
  switch (unit.kind) {
    case RangeUnit::Kind::counts: {
      if (one.depth() == CV_16U) {
        out.range = one;
      } else if (one.depth() == CV_8U) {
        one.convertTo(out.range, CV_16U);
      } else {
        return fail(Errc::bad_input, "range image of type " + cv::typeToString(image.type()) +
                                         " cannot be read as counts (need 8- or 16-bit)");
      }
      out.unit_mm = static_cast<float>(unit.value);
      return out;
    }
    case RangeUnit::Kind::metres:
      if (one.depth() == CV_32F) {
        out.range = one;
      } else if (one.depth() == CV_64F || one.depth() == CV_16U || one.depth() == CV_8U) {
        one.convertTo(out.range, CV_32F);
      } else {
        return fail(Errc::bad_input, "range image of type " + cv::typeToString(image.type()) + " cannot be metres");
      }
      return out;
    case RangeUnit::Kind::disparity: {
      cv::Mat d;
      one.convertTo(d, CV_32F);
      out.range.create(d.size(), CV_32FC1);
      const float k_m = static_cast<float>(unit.value / 1000.0);
      for (int y = 0; y < d.rows; ++y) {
        const float* in = d.ptr<float>(y);
        float* o = out.range.ptr<float>(y);
        for (int x = 0; x < d.cols; ++x) o[x] = in[x] > 0 ? k_m / in[x] : 0.f;  // 0 disparity = unknown
      }
      return out;
    }
  }
  return fail(Errc::internal, "unknown range unit");
}

}  // namespace rangesift::segment
