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

  void resize(int width, int height) { resize_ring(width, height, height); }

  // A width x height image of which only the last ring_rows() rows written are held: row y lives in slot
  // y mod ring_rows(), so writing row y overwrites row y - ring_rows(). The row count is rounded up to a power of
  // two (a mask, not a division, per row() call); if that reaches the height the plane is whole. For images that a
  // sweep makes and consumes top to bottom (see Sifter's blur_sweep), which then stay in cache.
  void resize_ring(int width, int height, int rows) {
    width_ = width;
    height_ = height;
    stride_ = stride_for(width);
    const int held = ring_size(height, rows);
    row_mask_ = held < height ? held - 1 : -1;
    const std::size_t need = static_cast<std::size_t>(stride_) * static_cast<std::size_t>(held) + 2 * kAlign;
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
  // Storage resize_ring(w, h, rows) needs for every w <= max_width and any h.
  [[nodiscard]] static std::size_t ring_capacity_for(int max_width, int rows) noexcept {
    return static_cast<std::size_t>(stride_for(max_width)) * static_cast<std::size_t>(power_of_two_at_least(rows)) +
           2 * kAlign;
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
  // Rows held: the height, or fewer for a ring.
  [[nodiscard]] int ring_rows() const noexcept { return row_mask_ < 0 ? height_ : static_cast<int>(row_mask_) + 1; }
  [[nodiscard]] float* row(int y) noexcept { return storage_.get() + kAlign + (y & row_mask_) * stride_; }
  [[nodiscard]] const float* row(int y) const noexcept { return storage_.get() + kAlign + (y & row_mask_) * stride_; }
  [[nodiscard]] float at(int y, int x) const noexcept { return row(y)[x]; }

 private:
  [[nodiscard]] static constexpr std::ptrdiff_t stride_for(int width) noexcept {
    return (static_cast<std::ptrdiff_t>(width) + kAlign - 1) / kAlign * kAlign + kAlign;
  }
  [[nodiscard]] static constexpr int power_of_two_at_least(int rows) noexcept {
    int held = 1;
    while (held < rows) held *= 2;
    return held;
  }
  // Rows a ring of at least `rows` holds in an image of `height` rows: a power of two, or the height.
  [[nodiscard]] static constexpr int ring_size(int height, int rows) noexcept {
    return rows >= height ? height : std::min(power_of_two_at_least(rows), height);
  }

  int width_ = 0;
  int height_ = 0;
  std::ptrdiff_t stride_ = 0;
  std::ptrdiff_t row_mask_ = -1;  // -1: whole image (y & -1 == y)
  std::size_t capacity_ = 0;
  hwy::AlignedFreeUniquePtr<float[]> storage_;
};

}  // namespace rangesift::sift
