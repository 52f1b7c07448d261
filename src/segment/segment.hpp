#pragma once
// A segment: one foreground region found in the range image, with its box in both cameras (thesis 8.1.2, 8.2).
#include <cstdint>

#include <opencv2/core/types.hpp>

#include "base/clock.hpp"

namespace rangesift::segment {

struct Segment {
  std::uint64_t sid = 0;       // running segment id, unique within one Segmenter instance (one session)
  std::uint64_t frame_id = 0;  // the fused frame it came from
  cv::Rect box_colour;         // colour-image pixels, clipped to the colour image, never empty
  cv::Rect box_range;          // range-image pixels
  int bin = 0;                 // range bin of the largest part (merged segments span adjacent bins)
  float median_range_mm = 0;   // median of the segment's valid range pixels, millimetres
  std::uint32_t pixel_count = 0;  // range pixels belonging to the segment
  Nanos t_colour_ns = 0, t_range_ns = 0;
  std::uint64_t bins_mask = 0;  // bit b set: the segment contains pixels of bin b
};

}  // namespace rangesift::segment
