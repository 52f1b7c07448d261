#pragma once
// Turning a decoded range file (16-bit PNG counts, 8-bit disparity, float metres) into what the Segmenter takes.
// Used by the `rangesift segment` tool and tests; no file I/O here (the product links no image codecs).
#include <opencv2/core/mat.hpp>
#include <string>
#include <string_view>

#include "base/error.hpp"

namespace rangesift::segment {

struct RangeUnit {
  enum class Kind { counts, metres, disparity };
  Kind kind = Kind::counts;
  // counts: millimetres per count (1 = mm); disparity: K in range_mm = K / value (focal length x baseline x the
  // file's disparity scale, in mm); metres: unused.
  double value = 1.0;
};

// "mm" | "m" | "counts:MM_PER_COUNT" (e.g. counts:0.2 for TUM's 5000 per metre) | "disparity:K".
Result<RangeUnit> parse_range_unit(std::string_view spec);

// The segmenter's range input for a decoded image: CV_16UC1 counts (unit_mm set), or CV_32FC1 metres (disparity is
// converted: 0 disparity = no return). 8-bit and 3-channel images (Middlebury disparity PNGs) use channel 0.
struct DecodedRange {
  cv::Mat range;
  float unit_mm = 1.f;
};
Result<DecodedRange> decode_range(const cv::Mat& image, const RangeUnit& unit, bool byteswap = false);

}  // namespace rangesift::segment
