#include "segment/binary_morphology.hpp"

#include <algorithm>

namespace rangesift::segment {

BinaryMorphology::BinaryMorphology(const cv::Mat& kernel) {
  const int ay = kernel.rows / 2, ax = kernel.cols / 2;
  for (int y = 0; y < kernel.rows; ++y) {
    const auto* k = kernel.ptr<std::uint8_t>(y);
    int first = -1, last = -1;
    for (int x = 0; x < kernel.cols; ++x) {
      if (k[x] == 0) continue;
      if (first < 0) first = x;
      last = x;
    }
    if (first >= 0) spans_.push_back(Span{y - ay, first - ax, last - ax});
  }
}

void BinaryMorphology::prefix(const cv::Mat& src) {
  const int rows = src.rows, cols = src.cols;
  const std::size_t need = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols + 1);
  if (ones_.size() < need) ones_.resize(need);
  for (int y = 0; y < rows; ++y) {
    const auto* p = src.ptr<std::uint8_t>(y);
    std::int32_t* c = ones_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(cols + 1);
    c[0] = 0;
    for (int x = 0; x < cols; ++x) c[x + 1] = c[x] + (p[x] != 0 ? 1 : 0);
  }
}

// A pixel stays set if every in-image pixel under the kernel is set.
void BinaryMorphology::erode(const cv::Mat& src, cv::Mat& dst) {
  prefix(src);
  const int rows = src.rows, cols = src.cols;
  for (int y = 0; y < rows; ++y) {
    auto* out = dst.ptr<std::uint8_t>(y);
    for (int x = 0; x < cols; ++x) {
      bool keep = true;
      for (const Span& s : spans_) {
        const int yy = y + s.dy;
        if (yy < 0 || yy >= rows) continue;
        const int x0 = std::max(0, x + s.left), x1 = std::min(cols - 1, x + s.right);
        if (x0 > x1) continue;
        const std::int32_t* c = ones_.data() + static_cast<std::size_t>(yy) * static_cast<std::size_t>(cols + 1);
        if (c[x1 + 1] - c[x0] != x1 - x0 + 1) {
          keep = false;
          break;
        }
      }
      out[x] = keep ? 255 : 0;
    }
  }
}

// A pixel becomes set if any in-image pixel under the kernel is set.
void BinaryMorphology::dilate(const cv::Mat& src, cv::Mat& dst) {
  prefix(src);
  const int rows = src.rows, cols = src.cols;
  for (int y = 0; y < rows; ++y) {
    auto* out = dst.ptr<std::uint8_t>(y);
    for (int x = 0; x < cols; ++x) {
      bool any = false;
      for (const Span& s : spans_) {
        const int yy = y + s.dy;
        if (yy < 0 || yy >= rows) continue;
        const int x0 = std::max(0, x + s.left), x1 = std::min(cols - 1, x + s.right);
        if (x0 > x1) continue;
        const std::int32_t* c = ones_.data() + static_cast<std::size_t>(yy) * static_cast<std::size_t>(cols + 1);
        if (c[x1 + 1] != c[x0]) {
          any = true;
          break;
        }
      }
      out[x] = any ? 255 : 0;
    }
  }
}

void BinaryMorphology::open(cv::Mat& mask) {
  scratch_.create(mask.size(), CV_8UC1);
  erode(mask, scratch_);
  dilate(scratch_, mask);
}

void BinaryMorphology::close(cv::Mat& mask) {
  scratch_.create(mask.size(), CV_8UC1);
  dilate(mask, scratch_);
  erode(scratch_, mask);
}

}  // namespace rangesift::segment
