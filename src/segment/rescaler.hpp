#pragma once
// Segment rescaling (thesis 8.3.1): make a segment look as if seen from the database reference distance. By similar
// triangles (f/h' = d/h) the pixel size of an object is proportional to 1/d, so the factor is s = d_measured / d_ref.
// Default policy is down-scale only (s <= 1; the thesis found up-scaling adds nothing SIFT can use); interpolation is
// INTER_AREA, the one suited to shrinking (AreaShrink / GreyAreaShrink: cv::resize(INTER_AREA)'s pixels, or within one
// grey level for BGR -> grey, without allocating).
#include <opencv2/core/mat.hpp>

#include "base/error.hpp"
#include "segment/area_shrink.hpp"
#include "segment/grey_area_shrink.hpp"
#include "segment/segment.hpp"

namespace rangesift::segment {

struct RescaleOptions {
  float reference_distance_mm = 3000;  // distance the database images were taken at, > 0
  bool allow_upscale = false;
  bool to_grey = true;   // SIFT works on luminance; converting after shrinking is cheaper
  int min_side_px = 16;  // a rescaled segment smaller than this on either side is refused
};

Status validate(const RescaleOptions& options);

// Largest rescaled side produced (up-scaling a big box could otherwise ask for gigabytes).
inline constexpr int kMaxOutputSide = 8192;

struct Rescaled {
  cv::Mat image;      // view into the caller's buffer (CV_8UC1 if to_grey, else the input type)
  float scale;        // applied factor (1 = unchanged)
  float distance_mm;  // the segment's median range used
};

class Rescaler {
 public:
  // Throws std::invalid_argument (start-up only) for invalid options.
  explicit Rescaler(RescaleOptions options);
  // Movable, not copyable: a copy would share the scratch buffer with the original.
  Rescaler(const Rescaler&) = delete;
  Rescaler& operator=(const Rescaler&) = delete;
  Rescaler(Rescaler&&) noexcept = default;
  Rescaler& operator=(Rescaler&&) noexcept = default;

  // `buffer` is the backing store: a cv::Mat wrapping a pooled buffer (user data: never reallocated, an error if too
  // small) or an OpenCV-owned/empty Mat (grown when too small, so it stops allocating once warmed up).
  // colour_bgr: CV_8UC3 (BGR) or CV_8UC1.
  Result<Rescaled> process(const cv::Mat& colour_bgr, const Segment& seg, cv::Mat& buffer);

  [[nodiscard]] const RescaleOptions& options() const noexcept { return options_; }
  // Scale factor the policy gives for a segment at distance_mm (exposed for tests and the CLI).
  [[nodiscard]] float scale_for(float distance_mm) const noexcept;

 private:
  RescaleOptions options_;
  cv::Mat scratch_;             // backing store of the grey crop before up-scaling
  AreaShrink shrink_;           // CV_8UC1 input, down-scaled: its tables are reused (no allocation once warmed up)
  GreyAreaShrink grey_shrink_;  // BGR input down-scaled to grey (the daemon's case): likewise
};

// A header of `size`/`type` on the front of `backing` (grown if it is OpenCV-owned and too small). Fails if `backing`
// wraps user memory that is too small. Exposed for reuse by other stages.
Result<cv::Mat> view_into(cv::Mat& backing, cv::Size size, int type);

}  // namespace rangesift::segment
