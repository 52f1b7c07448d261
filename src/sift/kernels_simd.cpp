// Highway versions of the scale-space kernels, compiled once per SIMD target
// (foreach_target) and dispatched at run time to the best one the CPU has. Each
// must compute what kernels_scalar.cpp computes (up to FMA rounding).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sift/kernels_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
//
#include <algorithm>
#include <cmath>
#include <numbers>

#include "hwy/highway.h"
#include "sift/kernels.hpp"

HWY_BEFORE_NAMESPACE();
namespace rangesift::sift::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

inline int Reflect101(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) {
    if (i < 0) i = -i;
    if (i >= n) i = 2 * n - 2 - i;
  }
  return i;
}

void U8ToFloat(const std::uint8_t* src, std::ptrdiff_t stride, int width, int height, Plane& dst) {
  const hn::ScalableTag<float> d;
  const hn::Rebind<std::int32_t, decltype(d)> di;
  const hn::Rebind<std::uint8_t, decltype(d)> du8;
  const int n = static_cast<int>(hn::Lanes(d));
  dst.resize(width, height);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* s = src + y * stride;
    float* o = dst.row(y);
    int x = 0;
    // The source is the caller's image: never read past its last column.
    for (; x + n <= width; x += n) hn::StoreU(hn::ConvertTo(d, hn::PromoteTo(di, hn::LoadU(du8, s + x))), d, o + x);
    for (; x < width; ++x) o[x] = static_cast<float>(s[x]);
  }
}

void Upsample2x(const Plane& src, Plane& dst, KernelScratch& scratch) {
  const hn::ScalableTag<float> d;
  const int n = static_cast<int>(hn::Lanes(d));
  const int w = src.width(), h = src.height();
  dst.resize(2 * w, 2 * h);
  scratch.row.resize(w + 2 + n, 1);
  float* v = scratch.row.row(0) + 1;
  const auto three_quarters = hn::Set(d, 0.75f), quarter = hn::Set(d, 0.25f);
  for (int yy = 0; yy < 2 * h; ++yy) {
    const int y = yy / 2;
    const int y2 = (yy % 2 == 0) ? std::max(y - 1, 0) : std::min(y + 1, h - 1);
    const float* a = src.row(y);
    const float* b = src.row(y2);
    for (int x = 0; x < w; x += n) {
      hn::StoreU(hn::Add(hn::Mul(three_quarters, hn::LoadU(d, a + x)), hn::Mul(quarter, hn::LoadU(d, b + x))), d,
                 v + x);
    }
    v[-1] = v[0];
    v[w] = v[w - 1];
    float* o = dst.row(yy);
    int x = 0;
    for (; x + n <= w; x += n) {
      const auto c = hn::Mul(three_quarters, hn::LoadU(d, v + x));
      const auto even = hn::Add(c, hn::Mul(quarter, hn::LoadU(d, v + x - 1)));
      const auto odd = hn::Add(c, hn::Mul(quarter, hn::LoadU(d, v + x + 1)));
      hn::StoreInterleaved2(even, odd, d, o + 2 * x);
    }
    for (; x < w; ++x) {
      o[2 * x] = 0.75f * v[x] + 0.25f * v[x - 1];
      o[2 * x + 1] = 0.75f * v[x] + 0.25f * v[x + 1];
    }
  }
}

void Downsample2x(const Plane& src, Plane& dst) {
  const int w = src.width() / 2, h = src.height() / 2;
  dst.resize(w, h);
  for (int y = 0; y < h; ++y) {
    const float* s = src.row(2 * y);
    float* o = dst.row(y);
    for (int x = 0; x < w; ++x) o[x] = s[2 * x];
  }
}

void GaussianBlur(const Plane& src, Plane& dst, const GaussKernel& kernel, KernelScratch& scratch) {
  const hn::ScalableTag<float> d;
  const int n = static_cast<int>(hn::Lanes(d));
  const int w = src.width(), h = src.height(), r = kernel.radius();
  const float* k = kernel.taps.data();
  dst.resize(w, h);
  scratch.row.resize(w + 2 * r + n, 1);
  float* tmp = scratch.row.row(0) + r;  // tmp[-r .. w+r) holds the vertically blurred row with reflected ends
  const auto k0 = hn::Set(d, k[0]);
  for (int y = 0; y < h; ++y) {
    const float* centre = src.row(y);
    for (int x = 0; x < w; x += n) {
      auto acc = hn::Mul(k0, hn::LoadU(d, centre + x));
      for (int t = 1; t <= r; ++t) {
        const float* up = src.row(y - t >= 0 ? y - t : Reflect101(y - t, h));
        const float* dn = src.row(y + t < h ? y + t : Reflect101(y + t, h));
        acc = hn::MulAdd(hn::Set(d, k[t]), hn::Add(hn::LoadU(d, up + x), hn::LoadU(d, dn + x)), acc);
      }
      hn::StoreU(acc, d, tmp + x);
    }
    for (int t = 1; t <= r; ++t) {
      tmp[-t] = tmp[Reflect101(-t, w)];
      tmp[w - 1 + t] = tmp[Reflect101(w - 1 + t, w)];
    }
    float* o = dst.row(y);
    for (int x = 0; x < w; x += n) {
      auto acc = hn::Mul(k0, hn::LoadU(d, tmp + x));
      for (int t = 1; t <= r; ++t) {
        acc = hn::MulAdd(hn::Set(d, k[t]), hn::Add(hn::LoadU(d, tmp + x - t), hn::LoadU(d, tmp + x + t)), acc);
      }
      hn::StoreU(acc, d, o + x);
    }
  }
}

void Subtract(const Plane& a, const Plane& b, Plane& out) {
  const hn::ScalableTag<float> d;
  const int n = static_cast<int>(hn::Lanes(d));
  out.resize(a.width(), a.height());
  for (int y = 0; y < a.height(); ++y) {
    const float* pa = a.row(y);
    const float* pb = b.row(y);
    float* po = out.row(y);
    for (int x = 0; x < a.width(); x += n) hn::StoreU(hn::Sub(hn::LoadU(d, pa + x), hn::LoadU(d, pb + x)), d, po + x);
  }
}

template <class D, class V>
V Atan2Positive(D d, V y, V x) {
  constexpr float pi = std::numbers::pi_v<float>;
  const auto ax = hn::Abs(x), ay = hn::Abs(y);
  const auto mn = hn::Min(ax, ay), mx = hn::Max(ax, ay);
  const auto a = hn::Div(mn, hn::Add(mx, hn::Set(d, 1e-30f)));
  const auto s = hn::Mul(a, a);
  auto p = hn::MulAdd(hn::Set(d, -0.04432655554792128f), s, hn::Set(d, 0.1555786518463281f));
  p = hn::MulAdd(p, s, hn::Set(d, -0.3258083974640975f));
  auto r = hn::MulAdd(hn::Mul(p, s), a, hn::Mul(hn::Set(d, 0.9997878412794807f), a));
  r = hn::IfThenElse(hn::Gt(ay, ax), hn::Sub(hn::Set(d, 0.5f * pi), r), r);
  const auto zero = hn::Zero(d);
  r = hn::IfThenElse(hn::Lt(x, zero), hn::Sub(hn::Set(d, pi), r), r);
  r = hn::IfThenElse(hn::Lt(y, zero), hn::Sub(hn::Set(d, 2.f * pi), r), r);
  const auto two_pi = hn::Set(d, 2.f * pi);
  return hn::IfThenElse(hn::Ge(r, two_pi), hn::Sub(r, two_pi), r);
}

void GradientPolar(const Plane& img, Plane& mag, Plane& ori) {
  const hn::ScalableTag<float> d;
  const int n = static_cast<int>(hn::Lanes(d));
  const int w = img.width(), h = img.height();
  mag.resize(w, h);
  ori.resize(w, h);
  std::fill(mag.row(0), mag.row(0) + w, 0.f);
  std::fill(ori.row(0), ori.row(0) + w, 0.f);
  std::fill(mag.row(h - 1), mag.row(h - 1) + w, 0.f);
  std::fill(ori.row(h - 1), ori.row(h - 1) + w, 0.f);
  for (int y = 1; y < h - 1; ++y) {
    const float* up = img.row(y - 1);
    const float* mid = img.row(y);
    const float* dn = img.row(y + 1);
    float* m = mag.row(y);
    float* o = ori.row(y);
    for (int x = 1; x < w - 1; x += n) {
      const auto dx = hn::Sub(hn::LoadU(d, mid + x + 1), hn::LoadU(d, mid + x - 1));
      const auto dy = hn::Sub(hn::LoadU(d, up + x), hn::LoadU(d, dn + x));
      hn::StoreU(hn::Sqrt(hn::MulAdd(dx, dx, hn::Mul(dy, dy))), d, m + x);
      hn::StoreU(Atan2Positive(d, dy, dx), d, o + x);
    }
    m[0] = m[w - 1] = 0.f;
    o[0] = o[w - 1] = 0.f;
  }
}

void FindExtremaRow(const Plane& prev, const Plane& cur, const Plane& next, int y, int x0, int x1, float threshold,
                    std::vector<int>& xs) {
  const hn::ScalableTag<float> d;
  const int n = static_cast<int>(hn::Lanes(d));
  const auto thr = hn::Set(d, threshold);
  const auto zero = hn::Zero(d);
  const float* rows[9] = {prev.row(y - 1), prev.row(y),     prev.row(y + 1), cur.row(y - 1), cur.row(y),
                          cur.row(y + 1),  next.row(y - 1), next.row(y),     next.row(y + 1)};
  for (int x = x0; x < x1; x += n) {
    const auto v = hn::LoadU(d, rows[4] + x);
    auto live = hn::And(hn::Gt(hn::Abs(v), thr), hn::FirstN(d, static_cast<std::size_t>(x1 - x)));
    if (hn::AllFalse(d, live)) continue;
    auto hi = hn::Max(hn::LoadU(d, rows[4] + x - 1), hn::LoadU(d, rows[4] + x + 1));
    auto lo = hn::Min(hn::LoadU(d, rows[4] + x - 1), hn::LoadU(d, rows[4] + x + 1));
    for (int i = 0; i < 9; ++i) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (i == 4) break;
        const auto nb = hn::LoadU(d, rows[i] + x + dx);
        hi = hn::Max(hi, nb);
        lo = hn::Min(lo, nb);
      }
    }
    const auto is_max = hn::And(hn::Gt(v, zero), hn::Ge(v, hi));
    const auto is_min = hn::And(hn::Lt(v, zero), hn::Le(v, lo));
    live = hn::And(live, hn::Or(is_max, is_min));
    if (hn::AllFalse(d, live)) continue;
    alignas(64) float flags[64];  // up to 2048-bit vectors
    hn::StoreU(hn::IfThenElseZero(live, hn::Set(d, 1.f)), d, flags);
    for (int i = 0; i < n; ++i) {
      if (flags[i] != 0.f) xs.push_back(x + i);
    }
  }
}

}  // namespace rangesift::sift::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace rangesift::sift {

HWY_EXPORT(U8ToFloat);
HWY_EXPORT(Upsample2x);
HWY_EXPORT(Downsample2x);
HWY_EXPORT(GaussianBlur);
HWY_EXPORT(Subtract);
HWY_EXPORT(GradientPolar);
HWY_EXPORT(FindExtremaRow);

namespace {
// Thin wrappers: HWY_DYNAMIC_DISPATCH resolves the best compiled target for
// this CPU on first use.
void u8_to_float(const std::uint8_t* src, std::ptrdiff_t stride, int width, int height, Plane& dst) {
  HWY_DYNAMIC_DISPATCH(U8ToFloat)(src, stride, width, height, dst);
}
void upsample2x(const Plane& src, Plane& dst, KernelScratch& scratch) {
  HWY_DYNAMIC_DISPATCH(Upsample2x)(src, dst, scratch);
}
void downsample2x(const Plane& src, Plane& dst) { HWY_DYNAMIC_DISPATCH(Downsample2x)(src, dst); }
void gaussian_blur(const Plane& src, Plane& dst, const GaussKernel& kernel, KernelScratch& scratch) {
  HWY_DYNAMIC_DISPATCH(GaussianBlur)(src, dst, kernel, scratch);
}
void subtract(const Plane& a, const Plane& b, Plane& out) { HWY_DYNAMIC_DISPATCH(Subtract)(a, b, out); }
void gradient_polar(const Plane& img, Plane& mag, Plane& ori) { HWY_DYNAMIC_DISPATCH(GradientPolar)(img, mag, ori); }
void find_extrema_row(const Plane& prev, const Plane& cur, const Plane& next, int y, int x0, int x1, float threshold,
                      std::vector<int>& xs) {
  HWY_DYNAMIC_DISPATCH(FindExtremaRow)
  (prev, cur, next, y, x0, x1, threshold, xs);
}
}  // namespace

const Kernels& simd_kernels() {
  static constexpr Kernels kSimd{u8_to_float, upsample2x,     downsample2x,    gaussian_blur,
                                 subtract,    gradient_polar, find_extrema_row};
  return kSimd;
}

const char* simd_target_name() {
  // The dispatcher chooses among the compiled targets; report the best one the
  // CPU supports.
  const std::int64_t supported = hwy::SupportedTargets() & HWY_TARGETS;
  return hwy::TargetName(supported & -supported);
}

}  // namespace rangesift::sift
#endif
