#include "segment/binary_morphology.hpp"

#include <algorithm>
#include <cstring>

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
    if (first < 0) continue;
    const Shape s{first - ax, last - ax};
    auto it = std::find_if(shapes_.begin(), shapes_.end(),
                           [&](const Shape& o) { return o.left == s.left && o.right == s.right; });
    if (it == shapes_.end()) it = shapes_.insert(shapes_.end(), s);
    spans_.push_back(Span{y - ay, s.left, s.right, static_cast<int>(it - shapes_.begin())});
  }
}

// erode: AND over the kernel of the in-image pixels (outside ones are neutral: 255); dilate: OR (neutral 0).
// Bin masks are mostly empty: only the band of rows holding set pixels (grown by the kernel for dilation) is
// computed, the rest of the output is zero.
void BinaryMorphology::apply(const cv::Mat& src, cv::Mat& dst, bool erode) {
  const int rows = src.rows, cols = src.cols;
  const auto row_bytes = static_cast<std::size_t>(cols);
  const std::size_t plane = row_bytes * static_cast<std::size_t>(rows);
  if (rows_.size() < plane * shapes_.size()) rows_.resize(plane * shapes_.size());
  const std::uint8_t neutral = erode ? 255 : 0;
  auto row_set = [&](int y) {
    const std::uint8_t* p = src.ptr<std::uint8_t>(y);
    int x = 0;
    for (; x + 8 <= cols; x += 8) {
      std::uint64_t v;
      std::memcpy(&v, p + x, sizeof v);
      if (v != 0) return true;
    }
    for (; x < cols; ++x) {
      if (p[x] != 0) return true;
    }
    return false;
  };
  int y0 = 0, y1 = rows;  // [y0, y1): rows with a set pixel
  while (y0 < rows && !row_set(y0)) ++y0;
  while (y1 > y0 && !row_set(y1 - 1)) --y1;
  // 1. Horizontal pass over the band, once per distinct kernel run.
  for (std::size_t k = 0; k < shapes_.size(); ++k) {
    const Shape& s = shapes_[k];
    for (int y = y0; y < y1; ++y) {
      const std::uint8_t* in = src.ptr<std::uint8_t>(y);
      std::uint8_t* out = rows_.data() + k * plane + static_cast<std::size_t>(y) * row_bytes;
      std::memset(out, neutral, row_bytes);
      for (int dx = s.left; dx <= s.right; ++dx) {
        const int x0 = std::max(0, -dx), x1 = std::min(cols, cols - dx);
        if (erode) {
          for (int x = x0; x < x1; ++x) out[x] &= in[x + dx];
        } else {
          for (int x = x0; x < x1; ++x) out[x] |= in[x + dx];
        }
      }
    }
  }
  // 2. Vertical pass: each output row combines the horizontal results of the rows under the kernel; a row outside the
  // band is all zero (erosion: the result is zero; dilation: it adds nothing).
  for (int y = 0; y < rows; ++y) {
    std::uint8_t* out = dst.ptr<std::uint8_t>(y);
    std::memset(out, neutral, row_bytes);
    bool zero = false;
    bool any = false;
    for (const Span& sp : spans_) {
      const int yy = y + sp.dy;
      if (yy < 0 || yy >= rows) continue;
      if (yy < y0 || yy >= y1) {
        if (erode) zero = true;
        if (erode) break;
        continue;
      }
      any = true;
      const std::uint8_t* h =
          rows_.data() + static_cast<std::size_t>(sp.shape) * plane + static_cast<std::size_t>(yy) * row_bytes;
      if (erode) {
        for (int x = 0; x < cols; ++x) out[x] &= h[x];
      } else {
        for (int x = 0; x < cols; ++x) out[x] |= h[x];
      }
    }
    if (zero || (erode && !any)) std::memset(out, 0, row_bytes);
  }
}

void BinaryMorphology::open(cv::Mat& mask) {
  scratch_.create(mask.size(), CV_8UC1);
  apply(mask, scratch_, true);
  apply(scratch_, mask, false);
}

void BinaryMorphology::close(cv::Mat& mask) {
  scratch_.create(mask.size(), CV_8UC1);
  apply(mask, scratch_, false);
  apply(scratch_, mask, true);
}

}  // namespace rangesift::segment
