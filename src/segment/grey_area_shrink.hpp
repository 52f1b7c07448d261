#pragma once
// BGR crop -> grey, area down-scaled, in one pass over the colour pixels (the rescaler's hot path). The crop is read
// once, row by row: each row is converted to OpenCV's grey (exact integer weights) and added, with its vertical
// weight, into an int32 accumulator row; a finished destination row is then reduced horizontally. Doing the vertical
// step first leaves the table-driven horizontal step one pass per destination row instead of one per source row.
// Both steps are Highway SIMD (dispatched at run time): the vertical one in integers, the horizontal one gathers each
// destination cell's taps (a fixed count per cell, zero-padded) into a lane and sums them in float (exact for
// whole-number factors while the cell area is below 2^24 / 255 source pixels, i.e. any factor up to 256x256).
//
// Pixels against cv::cvtColor + cv::resize(INTER_AREA):
// - whole-number factors (OpenCV's resizeAreaFast_ path): identical (exact integer sums, exact in float, OpenCV's
//   rounding);
// - other factors: OpenCV's area weights rounded to 16.16 fixed point (each cell's weights sum to exactly 1, so flat
//   areas stay exact) and summed in another order, so a pixel may differ by one grey level where the exact value is
//   within ~0.01 of a rounding boundary (tests/segment/grey_area_shrink_test.cpp bounds the difference to 1 and the
//   share of differing pixels: measured 0.02 %).
// The SIMD and the scalar reference give identical pixels on every target (integer vertical step; the horizontal
// step's float operations in the same order, no fused multiply-add).
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace rangesift::segment {

class GreyAreaShrink {
 public:
  // `bgr` CV_8UC3 (a ROI is fine) -> `dst` CV_8UC1, caller-allocated, not larger than `bgr` on either side.
  // scalar_reference: run the scalar steps instead of the SIMD ones (tests).
  void process(const cv::Mat& bgr, cv::Mat& dst, bool scalar_reference = false);
  // Sizes tables and accumulators for sources up to `max_src` (e.g. the whole colour image) so that no later call
  // allocates.
  void reserve(cv::Size max_src);

 private:
  struct Tap {
    int di, si;       // destination and source index
    std::uint32_t w;  // weight: 16.16 fixed point, or 1 for whole-number factors
  };
  static int fixed_table(int ssize, int dsize, double scale, std::vector<Tap>& tab);
  static int integer_table(int dsize, int factor, std::vector<Tap>& tab);
  void build_horizontal(int xn, int width, int dst_width);
  void emit_row(const std::int32_t* acc, std::uint8_t* out, int dst_width, bool scalar_reference) const;

  std::vector<Tap> xtab_, ytab_;
  // The horizontal taps laid out with the same count per destination cell (zero-padded): a branch-free inner loop
  // (cells with 1 or 2 or 3 taps in an irregular pattern cost a mispredicted branch each, most of the time).
  int taps_ = 0;
  float post_ = 1.f;                 // final factor: 2^-32 (16.16 x 16.16 weights) or 1 / area (whole numbers)
  bool quarter_ = false;             // 2x2: OpenCV's (sum + 2) >> 2 rounding
  std::vector<std::int32_t> first_;  // per destination cell: first source column
  std::vector<float> hw_;            // tap k of cell d at [k * cells + d] (one vector load per tap for adjacent cells)
  std::vector<std::int32_t> acc_[2];
};

// One BGR row's grey values times w0 added to acc0 (and times w1 to acc1, if not null): the vertical step.
void accumulate_grey_row(const std::uint8_t* bgr, std::size_t width, std::int32_t w0, std::int32_t* acc0,
                         std::int32_t w1, std::int32_t* acc1, bool scalar_reference);
// One destination row from its accumulator row: cell d = round(post * sum_k acc[first[d] + k] * w[k * cells + d]),
// or (sum + 2) >> 2 if `quarter`: the horizontal step.
void horizontal_grey_row(const std::int32_t* acc, const std::int32_t* first, const float* w, std::size_t taps,
                         std::size_t cells, float post, bool quarter, std::uint8_t* out, bool scalar_reference);

}  // namespace rangesift::segment
