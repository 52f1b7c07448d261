#pragma once
// Opening and closing of a 0/255 mask with a structuring element whose rows are contiguous runs (OpenCV's ellipse,
// rectangle and cross all are), giving what cv::morphologyEx gives with its default border (pixels outside the image
// neither erode nor dilate) but without its per-call allocations, and faster: the mask is packed to one bit per pixel
// (64 pixels per word), so a horizontal erosion (dilation) by a kernel run is an AND (OR) of a few shifted words and
// the vertical step an AND (OR) of the rows the kernel covers. Separable by kernel row: each source row is processed
// horizontally once per distinct run of the kernel. Buffers are kept in members, so a warmed-up call allocates nothing.
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace rangesift::segment {

class BinaryMorphology {
 public:
  BinaryMorphology() = default;
  // An opening with `open_kernel`, then a closing with `close_kernel`; either may be empty (that step is skipped).
  // Kernels: CV_8UC1, odd sides up to 127, anchor at the centre, each row's non-zero entries contiguous (or none).
  BinaryMorphology(const cv::Mat& open_kernel, const cv::Mat& close_kernel);

  [[nodiscard]] bool empty() const noexcept { return open_.spans.empty() && close_.spans.empty(); }
  // In place on `mask` (CV_8UC1, values 0 or 255): packed once, both steps on the bits, unpacked once.
  void apply(cv::Mat& mask);

 private:
  struct Span {
    int dy;     // kernel row offset from the anchor
    int shape;  // index into shapes (distinct left/right pairs)
  };
  struct Shape {
    int left, right;  // column offsets (inclusive) from the anchor
  };
  struct Kernel {
    std::vector<Span> spans;
    std::vector<Shape> shapes;
  };
  static Kernel runs_of(const cv::Mat& kernel);
  void pack(const cv::Mat& mask);
  void unpack(cv::Mat& mask) const;
  // bits_ eroded (or dilated) in place by `kernel`.
  template <bool Erode>
  void step(const Kernel& kernel);

  Kernel open_, close_;
  [[nodiscard]] std::size_t row_at(int y) const noexcept;  // index of row y's first word

  int rows_ = 0, cols_ = 0, words_ = 0;  // words_ per packed row
  int pad_ = 0;                          // neutral rows above and below: the largest |kernel row offset|
  std::size_t stride_ = 0, plane_ = 0;   // words per stored row (a fill word + the row), per plane
  std::vector<std::uint64_t> bits_;      // the packed mask (see row_at)
  std::vector<std::uint64_t> rows_h_;    // per kernel run: every row eroded/dilated horizontally
};

}  // namespace rangesift::segment
