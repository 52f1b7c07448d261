#include "segment/area_shrink.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "segment/area_taps.hpp"
#include "segment/grey_simd.hpp"

namespace rangesift::segment {
namespace {

inline std::uint8_t saturate_u8(float v) noexcept {  // cv::saturate_cast<uchar>(float): round half to even, clamp
  const long r = std::lrint(v);
  return static_cast<std::uint8_t>(std::clamp(r, 0L, 255L));
}

}  // namespace

void AreaShrink::bgr_to_grey(const cv::Mat& bgr, cv::Mat& grey) {
  for (int y = 0; y < bgr.rows; ++y) {
    bgr_to_grey_row(bgr.ptr<std::uint8_t>(y), grey.ptr<std::uint8_t>(y), static_cast<std::size_t>(bgr.cols));
  }
}

void AreaShrink::reserve(cv::Size max_src) {
  const auto w = static_cast<std::size_t>(std::max(0, max_src.width));
  const auto h = static_cast<std::size_t>(std::max(0, max_src.height));
  if (xtab_.size() < 2 * w + 2) xtab_.resize(2 * w + 2);
  if (ytab_.size() < 2 * h + 2) ytab_.resize(2 * h + 2);
  if (buf_.size() < w) {
    buf_.resize(w);
    sum_.resize(w);
  }
}

// OpenCV's computeResizeAreaTab (area_taps.hpp) as float weights.
int AreaShrink::area_table(int ssize, int dsize, double scale, std::vector<Alpha>& tab) {
  const auto need = static_cast<std::size_t>(ssize) * 2 + 2;
  if (tab.size() < need) tab.resize(need);
  int k = 0;
  for_each_area_tap(ssize, dsize, scale, [&](int dx, int sx, double alpha) {
    tab[static_cast<std::size_t>(k++)] = {dx, sx, static_cast<float>(alpha)};
  });
  return k;
}

// OpenCV's resizeAreaFast_ for whole-number factors (the only case it takes: the sizes divide exactly).
void AreaShrink::shrink_integer(const cv::Mat& src, cv::Mat& dst, int sx, int sy) {
  const int area = sx * sy;
  const float scale = 1.f / static_cast<float>(area);
  for (int dy = 0; dy < dst.rows; ++dy) {
    std::uint8_t* d = dst.ptr<std::uint8_t>(dy);
    const int y0 = dy * sy;
    if (sx == 2 && sy == 2) {  // its SIMD path (and scalar tail): rounding half up
      const std::uint8_t* a = src.ptr<std::uint8_t>(y0);
      const std::uint8_t* b = src.ptr<std::uint8_t>(y0 + 1);
      for (int dx = 0; dx < dst.cols; ++dx) {
        const int i = 2 * dx;
        d[dx] = static_cast<std::uint8_t>((a[i] + a[i + 1] + b[i] + b[i + 1] + 2) >> 2);
      }
      continue;
    }
    for (int dx = 0; dx < dst.cols; ++dx) {
      int sum = 0;
      for (int yy = 0; yy < sy; ++yy) {
        const std::uint8_t* s = src.ptr<std::uint8_t>(y0 + yy) + dx * sx;
        for (int xx = 0; xx < sx; ++xx) sum += s[xx];
      }
      d[dx] = saturate_u8(static_cast<float>(sum) * scale);
    }
  }
}

void AreaShrink::shrink(const cv::Mat& src, cv::Mat& dst) {
  // The same factor and fast-path test as cv::resize.
  const double scale_x = 1. / (static_cast<double>(dst.cols) / src.cols);
  const double scale_y = 1. / (static_cast<double>(dst.rows) / src.rows);
  const int ix = static_cast<int>(std::lround(scale_x)), iy = static_cast<int>(std::lround(scale_y));
  if (std::abs(scale_x - ix) < DBL_EPSILON && std::abs(scale_y - iy) < DBL_EPSILON) {
    shrink_integer(src, dst, ix, iy);
    return;
  }
  // OpenCV's ResizeArea_Invoker for one channel: per source row, the horizontally weighted sums (buf), accumulated
  // into the destination row with the vertical weight (sum); float throughout, in the same order.
  const int xn = area_table(src.cols, dst.cols, scale_x, xtab_);
  const int yn = area_table(src.rows, dst.rows, scale_y, ytab_);
  const auto w = static_cast<std::size_t>(dst.cols);
  if (buf_.size() < w) {
    buf_.resize(w);
    sum_.resize(w);
  }
  float* buf = buf_.data();
  float* sum = sum_.data();
  std::fill(sum, sum + w, 0.f);
  int prev_dy = ytab_[0].di;
  for (int j = 0; j < yn; ++j) {
    const float beta = ytab_[static_cast<std::size_t>(j)].alpha;
    const int dy = ytab_[static_cast<std::size_t>(j)].di;
    const std::uint8_t* s = src.ptr<std::uint8_t>(ytab_[static_cast<std::size_t>(j)].si);
    // A destination cell's entries are contiguous in the table: sum them in a register (same order from 0.f as
    // OpenCV's buf[di] += ..., so the same float result) instead of through memory, a store-to-load chain per add.
    float acc = 0.f;
    int cell = xtab_[0].di;
    for (int k = 0; k < xn; ++k) {
      const Alpha& a = xtab_[static_cast<std::size_t>(k)];
      if (a.di != cell) {
        buf[cell] = acc;
        acc = 0.f;
        cell = a.di;
      }
      acc += static_cast<float>(s[a.si]) * a.alpha;
    }
    buf[cell] = acc;
    if (dy != prev_dy) {
      std::uint8_t* d = dst.ptr<std::uint8_t>(prev_dy);
      for (std::size_t x = 0; x < w; ++x) {
        d[x] = saturate_u8(sum[x]);
        sum[x] = beta * buf[x];
      }
      prev_dy = dy;
    } else {
      for (std::size_t x = 0; x < w; ++x) sum[x] += beta * buf[x];
    }
  }
  std::uint8_t* d = dst.ptr<std::uint8_t>(prev_dy);
  for (std::size_t x = 0; x < w; ++x) d[x] = saturate_u8(sum[x]);
}

}  // namespace rangesift::segment
