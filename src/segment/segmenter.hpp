#pragma once
// Range segmentation (thesis 8.2): partition the range image into N equal range bins in one pass (one binary mask per
// bin), optional morphological open/close against ToF speckle, contours per mask, bounding boxes, minimum-area filter,
// merge of objects that straddle a bin border, background rejection, projection onto the colour image, running SIDs.
//
// Allocation: every buffer (masks, labels, converted range, run and candidate vectors) is a member sized on the first
// frame of a size and reused, so a warmed-up process() allocates nothing. That is why contours and morphology are our
// own (ExternalBoxes, BinaryMorphology: same boxes and masks as cv::findContours(RETR_EXTERNAL) + boundingRect and
// cv::morphologyEx, which allocate on every call; tests/segment compares them); bench/segment counts allocations.
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <span>
#include <vector>

#include "base/clock.hpp"
#include "base/error.hpp"
#include "segment/binary_morphology.hpp"
#include "segment/calibration.hpp"
#include "segment/external_boxes.hpp"
#include "segment/segment.hpp"

namespace rangesift::segment {

struct SegmenterOptions {
  int bins = 9;  // equal-width bins over [min_range_mm, max_range_mm); 1..64
  float min_range_mm = 0, max_range_mm = 8000;
  float ignore_beyond_mm = 0;  // 0 = off; pixels farther than this never form a segment (background wall)
  float max_area_fraction =
      0.5f;              // a segment whose range box covers more than this fraction of the image is background
  int min_area_px = 30;  // range pixels a segment needs
  int morph_open = 0, morph_close = 0;  // kernel radius in range pixels (0 = off); kernel side 2r+1
  float merge_gap_mm = 150;  // merge adjacent-bin segments with overlapping boxes whose medians differ by <= this
  int max_segments = 64;     // per frame; beyond it the largest ones are kept (counted in stats)
  // Ground suppression (beyond the thesis): the floor an object stands on falls in the object's bin and joins it into
  // one blob. Seen from a camera at height h with focal length f, a floor's range grows upward by about z/(f*h) of
  // itself per image row, while upright objects change little. Pixels whose range grows upward (over +-ground_rows
  // rows) by more than this fraction per row are dropped. 0 = off; ~0.0015 suits a Kinect-like camera 0.5-1.5 m up.
  float ground_slope = 0;
  int ground_rows = 3;
};

Status validate(const SegmenterOptions& options);

struct RangeInput {
  const cv::Mat& range;                 // CV_16UC1 in unit_mm per count, or CV_32FC1 in metres
  float unit_mm = 1.f;                  // CV_16UC1 only
  std::uint16_t invalid_high = 0xffff;  // CV_16UC1 only: raw values >= this mean "no return" (saturation); 0 also does
};

struct SegmenterStats {
  std::uint64_t frames = 0;               // process() calls that got past input validation
  std::uint64_t bad_input = 0;            // process() calls rejected with an error
  std::uint64_t all_invalid = 0;          // frames without a single valid range pixel
  std::uint64_t segments = 0;             // segments published
  std::uint64_t merged = 0;               // bin-border merges performed
  std::uint64_t rejected_small = 0;       // below min_area_px
  std::uint64_t rejected_background = 0;  // above max_area_fraction
  std::uint64_t rejected_outside = 0;     // box fell outside the colour image after projection
  std::uint64_t rejected_overflow = 0;    // beyond max_segments
  std::uint64_t ground_pixels = 0;        // pixels removed by ground suppression
  std::uint64_t merge_skipped = 0;        // frames with too many candidate blobs to merge (speckle)
};

class Segmenter {
 public:
  // Throws std::invalid_argument (start-up only) if options or calibration are invalid; use validate() first to get
  // an error value instead.
  Segmenter(SegmenterOptions options, Calibration calibration);
  // Movable, not copyable: a copy would share the reused cv::Mat buffers with the original.
  Segmenter(const Segmenter&) = delete;
  Segmenter& operator=(const Segmenter&) = delete;
  Segmenter(Segmenter&&) noexcept = default;
  Segmenter& operator=(Segmenter&&) noexcept = default;

  // Segments of one fused frame. The span stays valid until the next process() or set_options() call. Errors: empty or
  // wrongly typed range image, invalid colour size, calibration that does not fit these sizes.
  Result<std::span<const Segment>> process(cv::Size colour_size, const RangeInput& range, std::uint64_t frame_id,
                                           Nanos t_colour, Nanos t_range);

  Status set_options(const SegmenterOptions& options);
  Status set_calibration(const Calibration& calibration);
  [[nodiscard]] const SegmenterOptions& options() const noexcept { return options_; }
  [[nodiscard]] const Calibration& calibration() const noexcept { return calibration_; }
  [[nodiscard]] const SegmenterStats& stats() const noexcept { return stats_; }
  // The range image converted to millimetres of the last frame (CV_16UC1, 0 = invalid) and the per-pixel bin label
  // (CV_8UC1, 255 = none): for debugging views and tests.
  [[nodiscard]] const cv::Mat& range_mm() const noexcept { return mm_; }
  [[nodiscard]] const cv::Mat& labels() const noexcept { return labels_; }

 private:
  struct Candidate {
    cv::Rect box;
    std::uint64_t bins_mask;
    int bin;  // bin of the largest part
    std::uint32_t count;
    std::uint32_t bin_count;  // pixels of `bin` (decides the bin of a merged segment)
    float median_mm;
    bool alive;
  };

  std::size_t convert_and_label(const RangeInput& in);  // returns the number of valid pixels
  void suppress_ground();
  void find_candidates();
  void merge_candidates();
  bool project(const Candidate& c, cv::Size colour_size, cv::Rect& out) const;
  std::uint8_t label_of(std::uint16_t mm) const noexcept;
  void build_lut(float unit_mm, std::uint16_t invalid_high);
  std::optional<std::uint16_t> median_of(const cv::Rect& box, std::uint64_t bins_mask, std::uint32_t* count);

  SegmenterOptions options_;
  Calibration calibration_;
  SegmenterStats stats_{};
  std::uint64_t next_sid_ = 1;

  cv::Mat mm_;                             // CV_16UC1 millimetres, 0 = invalid
  cv::Mat labels_;                         // CV_8UC1 bin index, 255 = none
  std::vector<cv::Mat> masks_;             // one CV_8UC1 per bin
  std::vector<std::uint32_t> bin_pixels_;  // labelled pixels per bin of the current frame
  BinaryMorphology morphology_;
  ExternalBoxes external_;
  std::vector<cv::Rect> boxes_;  // one mask's regions
  std::vector<Candidate> candidates_;
  std::vector<Segment> segments_;
  std::vector<std::uint32_t> histogram_;  // median scratch, one counter per mm over the binned range
  // CV_16UC1 input: raw value -> millimetres and -> bin label, rebuilt when the unit, saturation value or bins change.
  std::vector<std::uint16_t> lut_mm_;
  std::vector<std::uint8_t> lut_label_;
  float lut_unit_mm_ = -1;
  std::uint16_t lut_invalid_high_ = 0;
};

}  // namespace rangesift::segment
