#pragma once
// Opening and closing of a 0/255 mask with a structuring element whose rows are contiguous runs (OpenCV's ellipse,
// rectangle and cross all are), giving what cv::morphologyEx gives with its default border (pixels outside the image
// neither erode nor dilate) but without its per-call allocations. Separable by kernel row: each source row is eroded
// (dilated) horizontally once per distinct run of the kernel, then every output row is the AND (OR) of those
// horizontal results of the rows the kernel covers; byte-wise loops the compiler vectorises, buffers kept in members.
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
  // In place on `mask` (CV_8UC1, values 0 or 255).
  void open(cv::Mat& mask);
  void close(cv::Mat& mask);

 private:
  struct Span {
    int dy, left, right;  // kernel row offset and column offsets (inclusive) from the anchor
    int shape;            // index into shapes_ (distinct left/right pairs)
  };
  struct Shape {
    int left, right;
  };
  void apply(const cv::Mat& src, cv::Mat& dst, bool erode);

  std::vector<Span> spans_;
  std::vector<Shape> shapes_;
  std::vector<std::uint8_t> rows_;  // per shape, per source row: the horizontally eroded/dilated row
  cv::Mat scratch_;
};

}  // namespace rangesift::segment
