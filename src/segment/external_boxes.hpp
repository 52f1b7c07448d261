#pragma once
// Bounding boxes of the outermost 8-connected regions of a binary mask: what cv::findContours(RETR_EXTERNAL) followed
// by cv::boundingRect gives, in the same order, without its per-call heap allocations (findContours copies the image
// with a border and builds a vector per contour). Works on horizontal runs: regions are unions of 8-connected
// foreground runs; the background is unions of 4-connected gap runs, and a region is outermost exactly when it
// touches the image border or the background component connected to the border (a region inside another's hole
// touches only that hole). All buffers are members sized for the worst case of the first mask of a given size.
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace rangesift::segment {

class ExternalBoxes {
 public:
  // `mask`: CV_8UC1, non-zero = foreground. Appends nothing on an empty mask. `out` is cleared first; it allocates
  // only if its capacity is below the number of regions.
  void find(const cv::Mat& mask, std::vector<cv::Rect>& out);

 private:
  struct Run {
    int x0, x1;  // inclusive
    int y;
    int left, right;  // fg runs: index of the gap run on each side in the same row, -1 at the image edge
  };
  void reserve_for(cv::Size size);
  static int find_root(std::vector<int>& parent, int i) noexcept;
  static void unite(std::vector<int>& parent, int a, int b) noexcept;

  cv::Size sized_for_{0, 0};
  std::vector<Run> fg_, bg_;
  std::vector<int> fg_row_, bg_row_;  // first run index of each row, rows + 1 entries
  std::vector<int> fg_parent_, bg_parent_;
  std::vector<std::uint8_t> bg_outer_;  // per bg root: connected to the border
  std::vector<std::uint8_t> fg_outer_;  // per fg root: touches the border or the outer background
  std::vector<int> order_;              // fg roots in order of their first pixel (raster scan)
  std::vector<cv::Rect> root_box_;      // per fg root: x0, y0, x1, y1 (inclusive) while collecting
};

}  // namespace rangesift::segment
