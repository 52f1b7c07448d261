#include "segment/binary_morphology.hpp"

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <cstring>

#include "segment/mask_bits_simd.hpp"

namespace rangesift::segment {

// The packed rows are byte-addressed by the SIMD packer and word-addressed here.
static_assert(std::endian::native == std::endian::little, "packed mask rows assume a little-endian machine");

namespace {

// Words [begin, end) of packed rows eroded (ANDed) or dilated (ORed) horizontally by the run [left, right]: bit x of
// the result combines source pixels x+left .. x+right. Rows are stored back to back with a fill word between them
// holding the neutral value, so one loop over the whole plane is right at every row end (a row's last word reads
// the fill word after it, its first word the fill word before it), needs no branches and vectorises.
template <bool Erode>
void horizontal(const std::uint64_t* in, std::uint64_t* out, std::size_t begin, std::size_t end, int left,
                int right) noexcept {
  for (std::size_t j = begin; j < end; ++j) out[j] = Erode ? ~std::uint64_t{0} : 0;
  for (int dx = left; dx <= right; ++dx) {
    if (dx == 0) {
      for (std::size_t j = begin; j < end; ++j) out[j] = Erode ? (out[j] & in[j]) : (out[j] | in[j]);
    } else if (dx > 0) {
      for (std::size_t j = begin; j < end; ++j) {
        const std::uint64_t v = (in[j] >> dx) | (in[j + 1] << (64 - dx));
        out[j] = Erode ? (out[j] & v) : (out[j] | v);
      }
    } else {
      const int d = -dx;
      for (std::size_t j = begin; j < end; ++j) {
        const std::uint64_t v = (in[j] << d) | (in[j - 1] >> (64 - d));
        out[j] = Erode ? (out[j] & v) : (out[j] | v);
      }
    }
  }
}

}  // namespace

BinaryMorphology::Kernel BinaryMorphology::runs_of(const cv::Mat& kernel) {
  Kernel out;
  if (kernel.empty()) return out;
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
    auto it = std::find_if(out.shapes.begin(), out.shapes.end(),
                           [&](const Shape& o) { return o.left == s.left && o.right == s.right; });
    if (it == out.shapes.end()) it = out.shapes.insert(out.shapes.end(), s);
    out.spans.push_back(Span{y - ay, static_cast<int>(it - out.shapes.begin())});
  }
  return out;
}

BinaryMorphology::BinaryMorphology(const cv::Mat& open_kernel, const cv::Mat& close_kernel)
    : open_(runs_of(open_kernel)), close_(runs_of(close_kernel)) {
  for (const Kernel* k : {&open_, &close_}) {
    for (const Span& sp : k->spans) pad_ = std::max(pad_, std::abs(sp.dy));
  }
}

// Layout: pad_ rows of neutral words above and below the image (out-of-image rows for the vertical step), and each
// row as [fill][words_ words][...], i.e. row y's words start at (pad_ + y) * stride_ + 1 and the word before them is
// the fill word the horizontal step reads past the row's left end (and the previous row's right end).
std::size_t BinaryMorphology::row_at(int y) const noexcept { return static_cast<std::size_t>(pad_ + y) * stride_ + 1; }

void BinaryMorphology::pack(const cv::Mat& mask) {
  rows_ = mask.rows;
  cols_ = mask.cols;
  words_ = (cols_ + 63) / 64;
  stride_ = static_cast<std::size_t>(words_) + 1;
  plane_ = static_cast<std::size_t>(rows_ + 2 * pad_) * stride_ + 1;  // + the fill word after the last row
  if (bits_.size() < plane_) bits_.resize(plane_);
  const std::size_t runs = std::max(open_.shapes.size(), close_.shapes.size());
  if (rows_h_.size() < plane_ * runs) rows_h_.resize(plane_ * runs);
  for (int y = 0; y < rows_; ++y)
    pack_mask_row(mask.ptr<std::uint8_t>(y), static_cast<std::size_t>(cols_), &bits_[row_at(y)]);
}

void BinaryMorphology::unpack(cv::Mat& mask) const {
  for (int y = 0; y < rows_; ++y)
    unpack_mask_row(&bits_[row_at(y)], static_cast<std::size_t>(cols_), mask.ptr<std::uint8_t>(y));
}

// erode: AND over the kernel of the in-image pixels (outside ones are neutral: 1); dilate: OR (neutral 0).
template <bool Erode>
void BinaryMorphology::step(const Kernel& kernel) {
  constexpr std::uint64_t kNeutral = Erode ? ~std::uint64_t{0} : 0;
  // Everything outside the image reads as neutral: the padding rows, the fill words, the bits past the last column.
  const std::size_t first = row_at(0) - 1, last = row_at(rows_ - 1) + static_cast<std::size_t>(words_);
  std::fill(bits_.begin(), bits_.begin() + static_cast<std::ptrdiff_t>(first), kNeutral);
  std::fill(bits_.begin() + static_cast<std::ptrdiff_t>(last), bits_.begin() + static_cast<std::ptrdiff_t>(plane_),
            kNeutral);
  const int tail = cols_ % 64;
  const std::uint64_t valid = tail != 0 ? (std::uint64_t{1} << tail) - 1 : ~std::uint64_t{0};
  for (int y = 0; y < rows_; ++y) {
    const std::size_t at = row_at(y);
    bits_[at - 1] = kNeutral;
    std::uint64_t& end_word = bits_[at + static_cast<std::size_t>(words_) - 1];
    end_word = Erode ? (end_word | ~valid) : (end_word & valid);
  }
  // 1. Horizontal pass over the whole plane (padding rows stay neutral), once per distinct kernel run.
  for (std::size_t k = 0; k < kernel.shapes.size(); ++k) {
    horizontal<Erode>(bits_.data(), rows_h_.data() + k * plane_, 1, plane_ - 1, kernel.shapes[k].left,
                      kernel.shapes[k].right);
  }
  // 2. Vertical pass into the image rows of bits_: each word combines the horizontal results of the rows under the
  // kernel (a padding row is neutral). The fill words get garbage; the next step resets them.
  const std::size_t begin = row_at(0), end = last;
  bool copied = false;
  for (const Span& sp : kernel.spans) {
    const std::uint64_t* h = rows_h_.data() + static_cast<std::size_t>(sp.shape) * plane_;
    const std::ptrdiff_t off = static_cast<std::ptrdiff_t>(sp.dy) * static_cast<std::ptrdiff_t>(stride_);
    std::uint64_t* out = bits_.data();
    if (!copied) {
      for (std::size_t j = begin; j < end; ++j) out[j] = h[static_cast<std::ptrdiff_t>(j) + off];
      copied = true;
    } else {
      for (std::size_t j = begin; j < end; ++j) {
        const std::uint64_t v = h[static_cast<std::ptrdiff_t>(j) + off];
        out[j] = Erode ? (out[j] & v) : (out[j] | v);
      }
    }
  }
}

void BinaryMorphology::apply(cv::Mat& mask) {
  if (empty()) return;
  pack(mask);
  if (!open_.spans.empty()) {
    step<true>(open_);
    step<false>(open_);
  }
  if (!close_.spans.empty()) {
    step<false>(close_);
    step<true>(close_);
  }
  unpack(mask);
}

}  // namespace rangesift::segment
