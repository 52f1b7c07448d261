#pragma once
// Opening and closing of a 0/255 mask with a structuring element whose rows are contiguous runs (OpenCV's ellipse,
// rectangle and cross all are), giving what cv::morphologyEx gives with its default border (pixels outside the image
// neither erode nor dilate) but without its per-call allocations: per-row prefix counts in a reused buffer make each
// output pixel one lookup per kernel row.
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace rangesift::segment {

class BinaryMorphology {
 public:
  BinaryMorphology() = default;
  // `kernel`: CV_8UC1, odd sides, anchor at the centre, each row's non-zero entries contiguous (or none).
  explicit BinaryMorphology(const cv::Mat& kernel);

  [[nodiscard]] bool empty() const noexcept { return spans_.empty(); }
  // In place on `mask` (CV_8UC1, values 0 or 255). `scratch` is reused across calls.
  void open(cv::Mat& mask);
  void close(cv::Mat& mask);

 private:
  struct Span {
    int dy, left, right;  // kernel row offset and column offsets (inclusive) from the anchor
  };
  void erode(const cv::Mat& src, cv::Mat& dst);
  void dilate(const cv::Mat& src, cv::Mat& dst);
  void prefix(const cv::Mat& src);

  std::vector<Span> spans_;
  std::vector<std::int32_t> ones_;  // per row, cols + 1 prefix counts of non-zero pixels
  cv::Mat scratch_;
};

}  // namespace rangesift::segment
