#include "segment/segmenter.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "segment/median.hpp"

namespace rangesift::segment {
namespace {

constexpr std::uint8_t kNoBin = 255;
constexpr std::size_t kMaxCandidates = 4096;  // per frame; beyond this contours are counted as overflow
// Merging is quadratic per pass; a frame with more candidate blobs than this is speckle, not a scene, and is not merged
// (bounds the worst case at 640x480 to tens of milliseconds instead of seconds).
constexpr std::size_t kMaxMergeCandidates = 512;

std::string fmtf(const char* f, double a, double b = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

cv::Mat make_kernel(int radius) {
  if (radius <= 0) return {};
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

bool adjacent_bins(std::uint64_t a, std::uint64_t b) noexcept { return (((a << 1) | (a >> 1)) & b) != 0; }

bool touching(const cv::Rect& a, const cv::Rect& b) noexcept {
  // Halves of one object split at a bin border share an edge rather than overlap: grow one box by a pixel.
  const cv::Rect grown(a.x - 1, a.y - 1, a.width + 2, a.height + 2);
  return (grown & b).area() > 0;
}

}  // namespace

Status validate(const SegmenterOptions& o) {
  if (o.bins < 1 || o.bins > 64) return fail(Errc::invalid_argument, fmtf("segment: bins = %g, must be 1..64", o.bins));
  if (!std::isfinite(o.min_range_mm) || !std::isfinite(o.max_range_mm) || o.min_range_mm < 0 ||
      o.max_range_mm <= o.min_range_mm || o.max_range_mm > 65535) {
    return fail(Errc::invalid_argument, fmtf("segment: range [%g, %g] mm must satisfy 0 <= min < max <= 65535",
                                             o.min_range_mm, o.max_range_mm));
  }
  if (!std::isfinite(o.ignore_beyond_mm) || o.ignore_beyond_mm < 0) {
    return fail(Errc::invalid_argument,
                fmtf("segment: ignore_beyond_mm = %g, must be >= 0 (0 = off)", o.ignore_beyond_mm));
  }
  if (!(o.max_area_fraction > 0 && o.max_area_fraction <= 1)) {
    return fail(Errc::invalid_argument,
                fmtf("segment: max_area_fraction = %g, must be in (0, 1]", o.max_area_fraction));
  }
  if (o.min_area_px < 1)
    return fail(Errc::invalid_argument, fmtf("segment: min_area_px = %g, must be >= 1", o.min_area_px));
  if (o.morph_open < 0 || o.morph_open > 15 || o.morph_close < 0 || o.morph_close > 15) {
    return fail(Errc::invalid_argument,
                fmtf("segment: morph_open = %g, morph_close = %g, each must be 0..15", o.morph_open, o.morph_close));
  }
  if (!std::isfinite(o.merge_gap_mm) || o.merge_gap_mm < 0) {
    return fail(Errc::invalid_argument, fmtf("segment: merge_gap_mm = %g, must be >= 0", o.merge_gap_mm));
  }
  if (!std::isfinite(o.ground_slope) || o.ground_slope < 0 || o.ground_rows < 1 || o.ground_rows > 32) {
    return fail(Errc::invalid_argument, fmtf("segment: ground_slope = %g (must be >= 0), ground_rows = %g (1..32)",
                                             o.ground_slope, o.ground_rows));
  }
  if (o.max_segments < 1 || o.max_segments > 4096) {
    return fail(Errc::invalid_argument, fmtf("segment: max_segments = %g, must be 1..4096", o.max_segments));
  }
  return {};
}

Segmenter::Segmenter(SegmenterOptions options, Calibration calibration) {
  if (auto s = set_options(options); !s) throw std::invalid_argument(s.error().what());
  if (auto s = set_calibration(calibration); !s) throw std::invalid_argument(s.error().what());
  candidates_.reserve(kMaxCandidates);
}

Status Segmenter::set_options(const SegmenterOptions& options) {
  if (auto s = validate(options); !s) return s;
  options_ = options;
  morphology_ = BinaryMorphology(make_kernel(options_.morph_open), make_kernel(options_.morph_close));
  bin_pixels_.assign(static_cast<std::size_t>(options_.bins), 0);
  masks_.resize(static_cast<std::size_t>(options_.bins));
  histogram_.assign(static_cast<std::size_t>(options_.max_range_mm - options_.min_range_mm) + 2, 0);
  lut_unit_mm_ = -1;  // bins changed: rebuild the 16-bit lookup on the next frame
  segments_.reserve(static_cast<std::size_t>(options_.max_segments));
  segments_.clear();
  return {};
}

Status Segmenter::set_calibration(const Calibration& calibration) {
  if (auto s = validate(calibration); !s) return s;
  calibration_ = calibration;
  segments_.clear();
  return {};
}

std::uint8_t Segmenter::label_of(std::uint16_t q) const noexcept {
  const float lo = options_.min_range_mm;
  const float hi = options_.max_range_mm;
  const float beyond = options_.ignore_beyond_mm > 0 ? options_.ignore_beyond_mm : hi;
  const float v = static_cast<float>(q);
  if (q == 0 || v < lo || v >= hi || v > beyond) return kNoBin;
  const float per_bin = static_cast<float>(options_.bins) / (hi - lo);
  return static_cast<std::uint8_t>(std::min(static_cast<int>((v - lo) * per_bin), options_.bins - 1));
}

namespace {
// Millimetres as a u16 (0 = invalid). Beyond 65.534 m a u16 cannot hold it; no range camera we target reaches that.
inline std::uint16_t quantise_mm(float mm) noexcept {
  return (mm >= 0.5f && mm < 65534.5f) ? static_cast<std::uint16_t>(mm + 0.5f) : 0;
}
}  // namespace

void Segmenter::build_lut(float unit_mm, std::uint16_t invalid_high) {
  lut_mm_.resize(65536);
  lut_label_.resize(65536);
  for (std::uint32_t v = 0; v < 65536; ++v) {
    const bool valid = v != 0 && v < invalid_high;
    const std::uint16_t q = valid ? quantise_mm(static_cast<float>(v) * unit_mm) : 0;
    lut_mm_[v] = q;
    lut_label_[v] = label_of(q);
  }
  lut_unit_mm_ = unit_mm;
  lut_invalid_high_ = invalid_high;
}

std::size_t Segmenter::convert_and_label(const RangeInput& in) {
  const cv::Mat& r = in.range;
  mm_.create(r.size(), CV_16UC1);
  labels_.create(r.size(), CV_8UC1);
  for (auto& m : masks_) {
    m.create(r.size(), CV_8UC1);  // ours, so continuous; cv::Mat::setTo would allocate a scalar buffer per call
    std::memset(m.data, 0, m.total());
  }
  std::fill(bin_pixels_.begin(), bin_pixels_.end(), 0u);
  std::uint32_t* bin_pixels = bin_pixels_.data();
  std::size_t valid = 0;
  if (r.type() == CV_16UC1) {
    // One table lookup per pixel instead of float arithmetic; rebuilt only when the input's unit changes.
    if (lut_unit_mm_ != in.unit_mm || lut_invalid_high_ != in.invalid_high) build_lut(in.unit_mm, in.invalid_high);
    const std::uint16_t* lut_mm = lut_mm_.data();
    const std::uint8_t* lut_label = lut_label_.data();
    const int rows = r.rows, cols = r.cols;
    for (int y = 0; y < rows; ++y) {
      const auto* raw = r.ptr<std::uint16_t>(y);
      auto* out_mm = mm_.ptr<std::uint16_t>(y);
      auto* out_label = labels_.ptr<std::uint8_t>(y);
      for (int x = 0; x < cols; ++x) {
        const std::uint16_t q = lut_mm[raw[x]];
        const std::uint8_t label = lut_label[raw[x]];
        out_mm[x] = q;
        out_label[x] = label;
        valid += q != 0 ? 1u : 0u;
        if (label != kNoBin) {
          masks_[label].ptr<std::uint8_t>(y)[x] = 255;
          ++bin_pixels[label];
        }
      }
    }
    return valid;
  }
  for (int y = 0; y < r.rows; ++y) {
    const auto* metres = r.ptr<float>(y);
    auto* out_mm = mm_.ptr<std::uint16_t>(y);
    auto* out_label = labels_.ptr<std::uint8_t>(y);
    for (int x = 0; x < r.cols; ++x) {
      const float m = metres[x];
      const std::uint16_t q = (std::isfinite(m) && m > 0) ? quantise_mm(m * 1000.f) : 0;
      const std::uint8_t label = label_of(q);
      out_mm[x] = q;
      out_label[x] = label;
      valid += q != 0 ? 1u : 0u;
      if (label != kNoBin) {
        masks_[label].ptr<std::uint8_t>(y)[x] = 255;
        ++bin_pixels[label];
      }
    }
  }
  return valid;
}

std::optional<std::uint16_t> Segmenter::median_of(const cv::Rect& box, std::uint64_t bins_mask, std::uint32_t* count) {
  // Value bounds of the bins in the mask: the direct histogram then only spans those millimetres.
  const int first = std::countr_zero(bins_mask);
  const int last = 63 - std::countl_zero(bins_mask);
  const float width = (options_.max_range_mm - options_.min_range_mm) / static_cast<float>(options_.bins);
  const float lo = std::max(0.f, options_.min_range_mm + width * static_cast<float>(first) - 1.f);
  const float hi = std::min(65535.f, options_.min_range_mm + width * static_cast<float>(last + 1) + 1.f);
  return median_u16_labelled(mm_(box), labels_(box), bins_mask, static_cast<std::uint16_t>(lo),
                             static_cast<std::uint16_t>(hi), histogram_, count);
}

void Segmenter::suppress_ground() {
  const int k = options_.ground_rows;
  const float per_row = options_.ground_slope * 2.0f * static_cast<float>(k);
  const int rows = mm_.rows, cols = mm_.cols;
  for (int y = k; y < rows - k; ++y) {
    const auto* up = mm_.ptr<std::uint16_t>(y - k);
    const auto* mid = mm_.ptr<std::uint16_t>(y);
    const auto* down = mm_.ptr<std::uint16_t>(y + k);
    auto* lab = labels_.ptr<std::uint8_t>(y);
    for (int x = 0; x < cols; ++x) {
      if (lab[x] == kNoBin || up[x] == 0 || down[x] == 0) continue;
      if (static_cast<float>(up[x]) - static_cast<float>(down[x]) > per_row * static_cast<float>(mid[x])) {
        masks_[lab[x]].ptr<std::uint8_t>(y)[x] = 0;
        lab[x] = kNoBin;
        ++stats_.ground_pixels;
      }
    }
  }
}

void Segmenter::find_candidates() {
  candidates_.clear();
  const std::uint32_t prefilter = static_cast<std::uint32_t>(std::max(1, options_.min_area_px / 4));
  for (int b = 0; b < options_.bins; ++b) {
    if (bin_pixels_[static_cast<std::size_t>(b)] == 0) continue;  // empty mask (before ground suppression)
    cv::Mat& mask = masks_[static_cast<std::size_t>(b)];
    morphology_.apply(mask);  // opening then closing (each optional)
    // Outermost regions only (findContours' RETR_EXTERNAL): a hole in an object is not another object.
    external_.find(mask, boxes_);
    for (const cv::Rect& box : boxes_) {
      if (static_cast<std::uint32_t>(box.area()) < prefilter) {
        ++stats_.rejected_small;
        continue;
      }
      // Pixels of this bin inside the box (the thesis' segment is the box, so same-bin pixels in it belong to it),
      // counted in the same pass as their median.
      const std::uint64_t bit = std::uint64_t{1} << b;
      std::uint32_t count = 0;
      const auto med = median_of(box, bit, &count);
      if (!med || count < prefilter) {  // no labelled pixel: only pixels added by the morphological closing
        ++stats_.rejected_small;
        continue;
      }
      if (candidates_.size() == kMaxCandidates) {
        ++stats_.rejected_overflow;
        continue;
      }
      candidates_.push_back(Candidate{box, bit, b, count, count, static_cast<float>(*med), true});
    }
  }
}

void Segmenter::merge_candidates() {
  if (candidates_.size() > kMaxMergeCandidates) {
    ++stats_.merge_skipped;
    return;
  }
  bool changed = true;
  while (changed) {
    changed = false;
    for (std::size_t i = 0; i < candidates_.size(); ++i) {
      Candidate& a = candidates_[i];
      if (!a.alive) continue;
      for (std::size_t j = i + 1; j < candidates_.size(); ++j) {
        Candidate& c = candidates_[j];
        // Only across a bin border: two parts of one single bin are separate contours for a reason (a gap). A part
        // of bin b may join a segment that already spans b and b+1 (noise scatters pixels near a border).
        const bool same_single_bin = a.bins_mask == c.bins_mask && std::popcount(a.bins_mask) == 1;
        if (!c.alive || same_single_bin || !adjacent_bins(a.bins_mask, c.bins_mask)) continue;
        if (std::abs(a.median_mm - c.median_mm) > options_.merge_gap_mm || !touching(a.box, c.box)) continue;
        a.box |= c.box;
        a.bins_mask |= c.bins_mask;
        if (c.bin_count > a.bin_count) {
          a.bin = c.bin;
          a.bin_count = c.bin_count;
        }
        a.count += c.count;
        if (const auto med = median_of(a.box, a.bins_mask, nullptr)) {
          a.median_mm = static_cast<float>(*med);
        }
        c.alive = false;
        ++stats_.merged;
        changed = true;
      }
    }
  }
}

bool Segmenter::project(const Candidate& c, cv::Size colour_size, cv::Rect& out) const {
  const cv::Size range_size = mm_.size();
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // colour-pixel edges
  switch (calibration_.mode) {
    case Calibration::Mode::colocated: {
      const double sx = static_cast<double>(colour_size.width) / range_size.width;
      const double sy = static_cast<double>(colour_size.height) / range_size.height;
      x0 = c.box.x * sx;
      y0 = c.box.y * sy;
      x1 = (c.box.x + c.box.width) * sx;
      y1 = (c.box.y + c.box.height) * sy;
      break;
    }
    case Calibration::Mode::linear: {
      const auto& k = calibration_;
      x0 = k.scale_x * c.box.x + k.offset_x;
      y0 = k.scale_y * c.box.y + k.offset_y;
      x1 = k.scale_x * (c.box.x + c.box.width) + k.offset_x;
      y1 = k.scale_y * (c.box.y + c.box.height) + k.offset_y;
      break;
    }
    case Calibration::Mode::pinhole: {
      const auto& kr = calibration_.range;
      const auto& kc = calibration_.colour;
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rot(calibration_.rotation.data());
      const Eigen::Vector3d t(calibration_.translation_mm[0], calibration_.translation_mm[1],
                              calibration_.translation_mm[2]);
      const bool radial = calibration_.range_kind == RangeKind::radial;
      double umin = 1e300, vmin = 1e300, umax = -1e300, vmax = -1e300;
      bool any = false;
      for (int y = c.box.y; y < c.box.y + c.box.height; ++y) {
        const auto* mm = mm_.ptr<std::uint16_t>(y);
        const auto* lab = labels_.ptr<std::uint8_t>(y);
        const double yn = (y - kr.cy) / kr.fy;
        for (int x = c.box.x; x < c.box.x + c.box.width; ++x) {
          if (mm[x] == 0 || lab[x] >= 64 || ((c.bins_mask >> lab[x]) & 1u) == 0) continue;
          const double xn = (x - kr.cx) / kr.fx;
          double z = mm[x];
          if (radial) z /= std::sqrt(1.0 + xn * xn + yn * yn);
          const Eigen::Vector3d p = rot * Eigen::Vector3d(xn * z, yn * z, z) + t;
          if (!(p.z() > 1e-3)) continue;  // behind the colour camera: cannot be seen there
          const double u = kc.fx * p.x() / p.z() + kc.cx;
          const double v = kc.fy * p.y() / p.z() + kc.cy;
          umin = std::min(umin, u);
          umax = std::max(umax, u);
          vmin = std::min(vmin, v);
          vmax = std::max(vmax, v);
          any = true;
        }
      }
      if (!any) return false;
      // Pixel centres -> edges: a range pixel covers about fx_colour/fx_range colour pixels.
      const double hx = 0.5 * kc.fx / kr.fx;
      const double hy = 0.5 * kc.fy / kr.fy;
      x0 = umin - hx + 0.5;
      x1 = umax + hx + 0.5;
      y0 = vmin - hy + 0.5;
      y1 = vmax + hy + 0.5;
      break;
    }
  }
  constexpr double eps = 1e-6;
  const double lim = 4.0 * kMaxImageSide;  // keeps the int conversion defined for absurd offsets
  auto clampd = [lim](double v) { return std::clamp(v, -lim, lim); };
  const int ix0 = static_cast<int>(std::floor(clampd(x0) + eps));
  const int iy0 = static_cast<int>(std::floor(clampd(y0) + eps));
  const int ix1 = static_cast<int>(std::ceil(clampd(x1) - eps));
  const int iy1 = static_cast<int>(std::ceil(clampd(y1) - eps));
  out = cv::Rect(ix0, iy0, ix1 - ix0, iy1 - iy0) & cv::Rect(0, 0, colour_size.width, colour_size.height);
  return out.area() > 0;
}

Result<std::span<const Segment>> Segmenter::process(cv::Size colour_size, const RangeInput& in, std::uint64_t frame_id,
                                                    Nanos t_colour, Nanos t_range) {
  segments_.clear();
  const cv::Mat& r = in.range;
  if (r.empty()) {
    ++stats_.bad_input;
    return fail(Errc::bad_input, "segment: range image is empty");
  }
  if (r.type() != CV_16UC1 && r.type() != CV_32FC1) {
    ++stats_.bad_input;
    return fail(Errc::bad_input, "segment: range image type " + cv::typeToString(r.type()) +
                                     " is not CV_16UC1 (unit_mm per count) or CV_32FC1 (metres)");
  }
  if (r.type() == CV_16UC1 && !(std::isfinite(in.unit_mm) && in.unit_mm > 0)) {
    ++stats_.bad_input;
    return fail(Errc::bad_input, fmtf("segment: range unit_mm = %g, must be > 0", in.unit_mm));
  }
  if (auto s = validate(calibration_, colour_size, r.size()); !s) {
    ++stats_.bad_input;
    return std::unexpected(s.error());
  }
  ++stats_.frames;
  if (convert_and_label(in) == 0) {
    ++stats_.all_invalid;
    return std::span<const Segment>{};
  }
  if (options_.ground_slope > 0) suppress_ground();
  find_candidates();
  merge_candidates();

  const double max_area = options_.max_area_fraction * static_cast<double>(r.total());
  for (auto& c : candidates_) {
    if (!c.alive) continue;
    if (c.count < static_cast<std::uint32_t>(options_.min_area_px)) {
      ++stats_.rejected_small;
      c.alive = false;
    } else if (static_cast<double>(c.box.area()) > max_area) {
      ++stats_.rejected_background;
      c.alive = false;
    }
  }
  // Too many: keep the largest (partition in place; no allocation).
  auto alive_end = std::partition(candidates_.begin(), candidates_.end(), [](const Candidate& c) { return c.alive; });
  const auto keep = static_cast<std::ptrdiff_t>(options_.max_segments);
  if (alive_end - candidates_.begin() > keep) {
    std::nth_element(candidates_.begin(), candidates_.begin() + keep - 1, alive_end,
                     [](const Candidate& a, const Candidate& b) { return a.count > b.count; });
    stats_.rejected_overflow += static_cast<std::uint64_t>(alive_end - candidates_.begin() - keep);
    alive_end = candidates_.begin() + keep;
  }
  // Stable output order: nearest first, then left to right.
  std::sort(candidates_.begin(), alive_end, [](const Candidate& a, const Candidate& b) {
    return a.median_mm != b.median_mm ? a.median_mm < b.median_mm : a.box.x < b.box.x;
  });
  for (auto it = candidates_.begin(); it != alive_end; ++it) {
    cv::Rect box_colour;
    if (!project(*it, colour_size, box_colour)) {
      ++stats_.rejected_outside;
      continue;
    }
    Segment s;
    s.sid = next_sid_++;
    s.frame_id = frame_id;
    s.box_colour = box_colour;
    s.box_range = it->box;
    s.bin = it->bin;
    s.median_range_mm = it->median_mm;
    s.pixel_count = it->count;
    s.t_colour_ns = t_colour;
    s.t_range_ns = t_range;
    s.bins_mask = it->bins_mask;
    segments_.push_back(s);
  }
  stats_.segments += segments_.size();
  return std::span<const Segment>(segments_.data(), segments_.size());
}

}  // namespace rangesift::segment
