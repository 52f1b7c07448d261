#include "segment/grey_area_shrink.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>

#include "segment/area_taps.hpp"

namespace rangesift::segment {
namespace {

constexpr int kOneShift = 16;  // weights in 16.16 fixed point: a destination cell's weights sum to exactly 1 << 16
constexpr std::int64_t kOne = std::int64_t{1} << kOneShift;

}  // namespace

void GreyAreaShrink::reserve(cv::Size max_src) {
  const auto w = static_cast<std::size_t>(std::max(0, max_src.width));
  const auto h = static_cast<std::size_t>(std::max(0, max_src.height));
  if (xtab_.size() < 2 * w + 2) xtab_.resize(2 * w + 2);
  if (ytab_.size() < 2 * h + 2) ytab_.resize(2 * h + 2);
  for (auto& a : acc_) {
    if (a.size() < w) a.resize(w);
  }
  if (first_.size() < w) first_.resize(w);
  if (hw_.size() < 3 * w + 3) hw_.resize(3 * w + 3);
}

// OpenCV's computeResizeAreaTab (each destination cell covers `scale` source pixels, the partial ones at its ends
// weighted by their covered fraction), with each cell's weights rounded to 16.16 and the rounding remainder put on its
// largest weight, so that a flat area stays exactly flat.
int GreyAreaShrink::fixed_table(int ssize, int dsize, double scale, std::vector<Tap>& tab) {
  const auto need = static_cast<std::size_t>(ssize) * 2 + 2;
  if (tab.size() < need) tab.resize(need);
  int k = 0;
  for_each_area_tap(ssize, dsize, scale, [&](int dx, int sx, double alpha) {
    tab[static_cast<std::size_t>(k++)] = {dx, sx, static_cast<std::uint32_t>(std::lround(alpha * kOne))};
  });
  // Per cell (its taps are consecutive): the rounding remainder onto the largest weight.
  for (int first = 0; first < k;) {
    int end = first;
    std::int64_t sum = 0;
    int largest = first;
    for (; end < k && tab[static_cast<std::size_t>(end)].di == tab[static_cast<std::size_t>(first)].di; ++end) {
      sum += tab[static_cast<std::size_t>(end)].w;
      if (tab[static_cast<std::size_t>(end)].w > tab[static_cast<std::size_t>(largest)].w) largest = end;
    }
    auto& w = tab[static_cast<std::size_t>(largest)].w;
    w = static_cast<std::uint32_t>(static_cast<std::int64_t>(w) + (kOne - sum));
    first = end;
  }
  return k;
}

// Whole-number factor: cell d covers source pixels d * factor .. d * factor + factor - 1, each with weight 1.
int GreyAreaShrink::integer_table(int dsize, int factor, std::vector<Tap>& tab) {
  const auto need = static_cast<std::size_t>(dsize) * static_cast<std::size_t>(factor);
  if (tab.size() < need) tab.resize(need);
  int k = 0;
  for (int d = 0; d < dsize; ++d) {
    for (int i = 0; i < factor; ++i) tab[static_cast<std::size_t>(k++)] = {d, d * factor + i, 1};
  }
  return k;
}

// xtab_ (taps sorted by cell, consecutive source columns) -> first_/hw_ with taps_ weights per cell. A cell near the
// right border starts further left (zero weights in front) so that every read stays inside the row.
void GreyAreaShrink::build_horizontal(int xn, int width, int dst_width) {
  int taps = 1;
  for (int k = 0, start = 0; k <= xn; ++k) {
    if (k == xn || xtab_[static_cast<std::size_t>(k)].di != xtab_[static_cast<std::size_t>(start)].di) {
      taps = std::max(taps, k - start);
      start = k;
    }
  }
  taps_ = std::min(taps, width);
  const auto cells = static_cast<std::size_t>(dst_width);
  const std::size_t n = cells * static_cast<std::size_t>(taps_);
  if (first_.size() < cells) first_.resize(cells);
  if (hw_.size() < n) hw_.resize(n);
  std::fill(hw_.begin(), hw_.begin() + static_cast<std::ptrdiff_t>(n), 0.f);
  for (int k = 0; k < xn;) {
    const int dx = xtab_[static_cast<std::size_t>(k)].di;
    const int x0 = std::min(xtab_[static_cast<std::size_t>(k)].si, width - taps_);
    first_[static_cast<std::size_t>(dx)] = x0;
    for (; k < xn && xtab_[static_cast<std::size_t>(k)].di == dx; ++k) {
      const Tap& t = xtab_[static_cast<std::size_t>(k)];
      hw_[static_cast<std::size_t>(t.si - x0) * cells + static_cast<std::size_t>(dx)] = static_cast<float>(t.w);
    }
  }
}

void GreyAreaShrink::emit_row(const std::int32_t* acc, std::uint8_t* out, int dst_width, bool scalar_reference) const {
  horizontal_grey_row(acc, first_.data(), hw_.data(), static_cast<std::size_t>(taps_),
                      static_cast<std::size_t>(dst_width), post_, quarter_, out, scalar_reference);
}

void GreyAreaShrink::process(const cv::Mat& bgr, cv::Mat& dst, bool scalar_reference) {
  if (bgr.empty() || dst.empty()) return;
  // The same factor and whole-number test as cv::resize.
  const double scale_x = 1. / (static_cast<double>(dst.cols) / bgr.cols);
  const double scale_y = 1. / (static_cast<double>(dst.rows) / bgr.rows);
  const int ix = static_cast<int>(std::lround(scale_x)), iy = static_cast<int>(std::lround(scale_y));
  const bool integer = std::abs(scale_x - ix) < DBL_EPSILON && std::abs(scale_y - iy) < DBL_EPSILON;
  int xn = 0, yn = 0;
  if (integer) {  // plain sums, then OpenCV's resizeAreaFast_ rounding
    xn = integer_table(dst.cols, ix, xtab_);
    yn = integer_table(dst.rows, iy, ytab_);
    post_ = 1.f / static_cast<float>(ix * iy);
    quarter_ = ix == 2 && iy == 2;  // its SIMD 2x2 path rounds half up
  } else {                          // 16.16 weights on both axes: the sum is 32.32 fixed point
    xn = fixed_table(bgr.cols, dst.cols, scale_x, xtab_);
    yn = fixed_table(bgr.rows, dst.rows, scale_y, ytab_);
    post_ = std::ldexp(1.f, -2 * kOneShift);
    quarter_ = false;
  }
  build_horizontal(xn, bgr.cols, dst.cols);
  const auto width = static_cast<std::size_t>(bgr.cols);
  for (auto& a : acc_) {
    if (a.size() < width) a.resize(width);
  }
  std::int32_t* cur = acc_[0].data();
  std::int32_t* next = acc_[1].data();
  std::memset(cur, 0, width * sizeof(std::int32_t));
  std::memset(next, 0, width * sizeof(std::int32_t));
  const Tap* ytab = ytab_.data();
  int cur_dy = 0;
  auto finish = [&] {
    emit_row(cur, dst.ptr<std::uint8_t>(cur_dy), dst.cols, scalar_reference);
    std::swap(cur, next);
    std::memset(next, 0, width * sizeof(std::int32_t));
    ++cur_dy;
  };
  for (int j = 0; j < yn; ++j) {
    const Tap& e = ytab[j];
    while (cur_dy < e.di) finish();
    const std::uint8_t* row = bgr.ptr<std::uint8_t>(e.si);
    // A source row on the border of two destination rows feeds both from one read.
    if (j + 1 < yn && ytab[j + 1].si == e.si && ytab[j + 1].di == e.di + 1) {
      accumulate_grey_row(row, width, static_cast<std::int32_t>(e.w), cur, static_cast<std::int32_t>(ytab[j + 1].w),
                          next, scalar_reference);
      ++j;
    } else {
      accumulate_grey_row(row, width, static_cast<std::int32_t>(e.w), cur, 0, nullptr, scalar_reference);
    }
  }
  while (cur_dy < dst.rows) finish();
}

}  // namespace rangesift::segment
