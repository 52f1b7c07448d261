#pragma once
// A float image with a SIMD-friendly row stride. Rows are padded so kernels may
// read and write whole vectors past the last column; resize() only reallocates
// when the new size needs more room (warm pipelines reuse it).
#include <algorithm>
#include <cstddef>

#include "hwy/aligned_allocator.h"

namespace rangesift::sift {

class Plane {
 public:
  // Padding in floats: a multiple of every vector length Highway may choose (up
  // to 2048-bit SVE).
  static constexpr std::ptrdiff_t kAlign = 64;

  void resize(int width, int height) {
    width_ = width;
    height_ = height;
    stride_ = (static_cast<std::ptrdiff_t>(width) + kAlign - 1) / kAlign * kAlign + kAlign;
    const std::size_t need = static_cast<std::size_t>(stride_) * static_cast<std::size_t>(height) + 2 * kAlign;
    if (need > capacity_) {
      storage_ = hwy::AllocateAligned<float>(need);
      capacity_ = need;
    }
  }

  // Storage resize(w, h) needs for every w, h with w * h <= max_pixels and h <= max_height: the stride is at most
  // w + 2 kAlign - 1, so stride * h <= w * h + (2 kAlign - 1) * h.
  [[nodiscard]] static std::size_t capacity_for(std::size_t max_pixels, int max_height) noexcept {
    return max_pixels + static_cast<std::size_t>(2 * kAlign - 1) * static_cast<std::size_t>(max_height) + 2 * kAlign;
  }
  // Allocates `floats` now so later resize() calls within it reuse the storage (start-up reservation), and writes it
  // once so that it is resident from now on (see base/resident.hpp).
  void reserve(std::size_t floats) {
    if (floats > capacity_) {
      storage_ = hwy::AllocateAligned<float>(floats);
      capacity_ = floats;
      std::fill_n(storage_.get(), floats, 0.0f);
    }
  }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }

  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }
  [[nodiscard]] std::ptrdiff_t stride() const noexcept { return stride_; }
  [[nodiscard]] float* row(int y) noexcept { return storage_.get() + kAlign + y * stride_; }
  [[nodiscard]] const float* row(int y) const noexcept { return storage_.get() + kAlign + y * stride_; }
  [[nodiscard]] float at(int y, int x) const noexcept { return row(y)[x]; }

 private:
  int width_ = 0;
  int height_ = 0;
  std::ptrdiff_t stride_ = 0;
  std::size_t capacity_ = 0;
  hwy::AlignedFreeUniquePtr<float[]> storage_;
};

}  // namespace rangesift::sift
