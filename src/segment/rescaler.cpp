#include "segment/rescaler.hpp"

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "segment/area_shrink.hpp"

namespace rangesift::segment {
namespace {

std::string fmtf(const char* f, double a, double b = 0, double c = 0) {
  char buf[220];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

}  // namespace

Status validate(const RescaleOptions& o) {
  if (!(std::isfinite(o.reference_distance_mm) && o.reference_distance_mm > 0)) {
    return fail(Errc::invalid_argument,
                fmtf("rescale: reference_distance_mm = %g, must be > 0", o.reference_distance_mm));
  }
  if (o.min_side_px < 1 || o.min_side_px > 4096) {
    return fail(Errc::invalid_argument, fmtf("rescale: min_side_px = %g, must be 1..4096", o.min_side_px));
  }
  return {};
}

Result<cv::Mat> view_into(cv::Mat& backing, cv::Size size, int type) {
  const std::size_t need = static_cast<std::size_t>(size.area()) * CV_ELEM_SIZE(type);
  const std::size_t have = backing.empty() ? 0 : backing.total() * backing.elemSize();
  if (have < need || !backing.isContinuous()) {
    if (!backing.empty() && backing.u == nullptr) {
      // User memory (e.g. a pooled buffer): never silently replaced by a heap buffer.
      return fail(Errc::exhausted, fmtf("rescale: buffer of %g bytes is too small for %g bytes (%g px)",
                                        static_cast<double>(have), static_cast<double>(need), size.area()));
    }
    backing.create(1, static_cast<int>(need), CV_8UC1);
  }
  return cv::Mat(size, type, backing.data);
}

Rescaler::Rescaler(RescaleOptions options) : options_(options) {
  if (auto s = validate(options_); !s) throw std::invalid_argument(s.error().what());
}

float Rescaler::scale_for(float distance_mm) const noexcept {
  const float s = distance_mm / options_.reference_distance_mm;
  return options_.allow_upscale ? s : std::min(s, 1.0f);
}

Result<Rescaled> Rescaler::process(const cv::Mat& colour, const Segment& seg, cv::Mat& buffer) {
  if (colour.empty()) return fail(Errc::bad_input, "rescale: colour image is empty");
  if (colour.type() != CV_8UC3 && colour.type() != CV_8UC1) {
    return fail(Errc::bad_input,
                "rescale: colour image type " + cv::typeToString(colour.type()) + " is not CV_8UC3 (BGR) or CV_8UC1");
  }
  const cv::Rect box = seg.box_colour & cv::Rect(0, 0, colour.cols, colour.rows);
  if (box.area() <= 0) {
    return fail(Errc::bad_input,
                fmtf("rescale: segment %g box is outside the colour image", static_cast<double>(seg.sid)));
  }
  const float d = seg.median_range_mm;
  if (!(std::isfinite(d) && d > 0)) {
    return fail(Errc::bad_input, fmtf("rescale: segment %g has no valid median range (%g mm)",
                                      static_cast<double>(seg.sid), static_cast<double>(d)));
  }
  const float s = scale_for(d);
  const cv::Size out_size(std::max(1, static_cast<int>(std::lround(box.width * static_cast<double>(s)))),
                          std::max(1, static_cast<int>(std::lround(box.height * static_cast<double>(s)))));
  if (out_size.width < options_.min_side_px || out_size.height < options_.min_side_px) {
    return fail(Errc::invalid_argument, fmtf("rescale: segment %g would be %gx%g px, below min_side_px",
                                             static_cast<double>(seg.sid), out_size.width, out_size.height));
  }
  if (out_size.width > kMaxOutputSide || out_size.height > kMaxOutputSide) {
    return fail(Errc::invalid_argument, fmtf("rescale: segment %g would be %gx%g px, too large",
                                             static_cast<double>(seg.sid), out_size.width, out_size.height));
  }
  const cv::Mat roi = colour(box);
  const bool grey = options_.to_grey && colour.channels() == 3;
  // Scratch and tables for the largest possible crop (the whole image) on the first frame: a segment larger than any
  // before must not allocate mid-stream.
  // (The grey crop scratch is only needed for up-scaling: down-scaling reads the colour crop directly.)
  if (grey && options_.allow_upscale && (scratch_.empty() || scratch_.total() * scratch_.elemSize() < colour.total())) {
    if (auto whole = view_into(scratch_, colour.size(), CV_8UC1); !whole) return std::unexpected(whole.error());
  }
  shrink_.reserve(colour.size());
  grey_shrink_.reserve(colour.size());
  if (buffer.empty() || buffer.u != nullptr) {  // an OpenCV-owned output buffer: likewise (pooled ones never grow)
    const int out_type = grey ? CV_8UC1 : colour.type();
    if (buffer.total() * buffer.elemSize() < colour.total() * CV_ELEM_SIZE(out_type)) {
      if (auto whole = view_into(buffer, colour.size(), out_type); !whole) return std::unexpected(whole.error());
    }
  }
  auto out = view_into(buffer, out_size, grey ? CV_8UC1 : colour.type());
  if (!out) return std::unexpected(out.error());
  const bool same = out_size == box.size();
  // Down-scaling to grey (the daemon's case) reads the colour crop once: grey conversion fused into the area shrink
  // (GreyAreaShrink, SIMD; OpenCV's pixels within one grey level, see grey_area_shrink.hpp).
  if (grey) {
    if (same) {
      AreaShrink::bgr_to_grey(roi, *out);
    } else if (s < 1) {
      grey_shrink_.process(roi, *out);
    } else {
      auto tmp = view_into(scratch_, box.size(), CV_8UC1);
      if (!tmp) return std::unexpected(tmp.error());
      AreaShrink::bgr_to_grey(roi, *tmp);
      cv::resize(*tmp, *out, out_size, 0, 0, cv::INTER_LINEAR);
    }
  } else if (same) {
    roi.copyTo(*out);
  } else if (s < 1 && roi.type() == CV_8UC1) {
    shrink_.shrink(roi, *out);
  } else {
    cv::resize(roi, *out, out_size, 0, 0, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
  // The scale actually applied (rounding to whole pixels), averaged over both axes.
  const float applied = 0.5f * (static_cast<float>(out_size.width) / static_cast<float>(box.width) +
                                static_cast<float>(out_size.height) / static_cast<float>(box.height));
  return Rescaled{*out, same ? 1.0f : applied, d};
}

}  // namespace rangesift::segment
