// Highway versions of the scale-space kernels, compiled once per SIMD target
// (foreach_target) and dispatched at run time to the best one the CPU has. Each
// must compute what kernels_scalar.cpp computes (up to FMA rounding).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sift/kernels_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
//
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>

#include "hwy/cache_control.h"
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

void U8ToFloatRows(const std::uint8_t* src, std::ptrdiff_t stride, Plane& dst, int y0, int y1) {
  const hn::ScalableTag<float> d;
  const hn::Rebind<std::int32_t, decltype(d)> di;
  const hn::Rebind<std::uint8_t, decltype(d)> du8;
  const int n = static_cast<int>(hn::Lanes(d));
  const int width = dst.width();
  for (int y = y0; y < y1; ++y) {
    const std::uint8_t* s = src + y * stride;
    float* o = dst.row(y);
    int x = 0;
    // The source is the caller's image: never read past its last column.
    for (; x + n <= width; x += n) hn::StoreU(hn::ConvertTo(d, hn::PromoteTo(di, hn::LoadU(du8, s + x))), d, o + x);
    for (; x < width; ++x) o[x] = static_cast<float>(s[x]);
  }
}

void Upsample2xRows(const Plane& src, Plane& dst, KernelScratch& scratch, int y0, int y1) {
  const hn::ScalableTag<float> d;
  const int n = static_cast<int>(hn::Lanes(d));
  const int w = src.width(), h = src.height();
  scratch.row.resize(w + 2 + n, 1);
  float* v = scratch.row.row(0) + 1;
  const auto three_quarters = hn::Set(d, 0.75f), quarter = hn::Set(d, 0.25f);
  for (int yy = y0; yy < y1; ++yy) {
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
  // The even columns of two vectors at a time. Still ~5 % of a 1296x964 full call either way: it waits on memory
  // (whole planes long out of cache), not on the copy.
  const int w = src.width() / 2, h = src.height() / 2;
  dst.resize(w, h);
  for (int y = 0; y < h; ++y) {
    const float* s = src.row(2 * y);
    float* o = dst.row(y);
    int x = 0;
#if HWY_TARGET != HWY_SCALAR  // one lane: no ConcatEven, and nothing to gain
    const hn::ScalableTag<float> d;
    const int n = static_cast<int>(hn::Lanes(d));
    for (; x + n <= w; x += n)
      hn::StoreU(hn::ConcatEven(d, hn::LoadU(d, s + 2 * x + n), hn::LoadU(d, s + 2 * x)), d, o + x);
#endif
    for (; x < w; ++x) o[x] = s[2 * x];
  }
}

#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
// The horizontal pass on AVX-512 for radii up to 15: each tap's shifted sources are built from aligned vectors of the
// row buffer by valignd, instead of two unaligned loads per tap that nearly always straddle cache lines (the loads
// bound the pass: 1.7x faster per row at radius 8). The same operations per pixel, in the same order.
constexpr int kAlignedPassMaxRadius = 15;
template <int T>
HWY_INLINE __m512 ShiftedLeft(__m512 prev, __m512 cur) {  // columns x - T .. x - T + 15 (cur at x)
  return _mm512_castsi512_ps(_mm512_alignr_epi32(_mm512_castps_si512(cur), _mm512_castps_si512(prev), 16 - T));
}
template <int T>
HWY_INLINE __m512 ShiftedRight(__m512 cur, __m512 next) {  // columns x + T .. x + T + 15
  return _mm512_castsi512_ps(_mm512_alignr_epi32(_mm512_castps_si512(next), _mm512_castps_si512(cur), T));
}
template <int R, int T = 1>
HWY_INLINE void AlignedTaps(const float* k, const __m512 (&v)[6], __m512 (&a)[4]) {
  if constexpr (T <= R) {
    const __m512 kt = _mm512_set1_ps(k[T]);
    for (int i = 0; i < 4; ++i) {
      a[i] =
          _mm512_fmadd_ps(kt, _mm512_add_ps(ShiftedLeft<T>(v[i], v[i + 1]), ShiftedRight<T>(v[i + 1], v[i + 2])), a[i]);
    }
    AlignedTaps<R, T + 1>(k, v, a);
  }
}
// Columns [0, returned) of one output row (and its DoG) in steps of 64; tmp (64-byte aligned) holds the vertically
// blurred row with kBlurMinPad readable columns on each side.
template <int R>
int AlignedHorizontalPass(const float* tmp, const float* k, int wv, float* o, float* gd, const float* centre) {
  int x = 0;
  for (; x + 64 <= wv; x += 64) {
    __m512 v[6];
    for (int i = 0; i < 6; ++i) v[i] = _mm512_load_ps(tmp + x - 16 + 16 * i);
    __m512 a[4];
    for (int i = 0; i < 4; ++i) a[i] = _mm512_mul_ps(_mm512_set1_ps(k[0]), v[i + 1]);
    AlignedTaps<R>(k, v, a);
    for (int i = 0; i < 4; ++i) _mm512_storeu_ps(o + x + 16 * i, a[i]);
    if (gd != nullptr) {
      for (int i = 0; i < 4; ++i) {
        _mm512_storeu_ps(gd + x + 16 * i, _mm512_sub_ps(a[i], _mm512_loadu_ps(centre + x + 16 * i)));
      }
    }
  }
  return x;
}
using AlignedPassFn = int (*)(const float*, const float*, int, float*, float*, const float*);
template <std::size_t... R>
constexpr std::array<AlignedPassFn, sizeof...(R)> AlignedPasses(std::index_sequence<R...>) {
  return {{(R == 0 ? nullptr : &AlignedHorizontalPass<static_cast<int>(R)>)...}};
}
constexpr auto kAlignedPasses = AlignedPasses(std::make_index_sequence<kAlignedPassMaxRadius + 1>());
#endif

void GaussianBlurRows(const Plane& src, Plane& dst, const GaussKernel& kernel, KernelScratch& scratch, Plane* dog,
                      int y0, int y1) {
  const hn::ScalableTag<float> d;
  const int n = static_cast<int>(hn::Lanes(d));
  const int w = src.width(), h = src.height(), r = kernel.radius();
  constexpr int kMaxRadius = 256;  // sigma <= 8 and S >= 1 give radius <= 222
  if (r > kMaxRadius) {
    scalar_kernels().gaussian_blur_rows(src, dst, kernel, scratch, dog, y0, y1);
    return;
  }
  const float* k = kernel.taps.data();
  // kBlurRowGroup output rows per step, their vertical pass a column chunk at a time: the chunk of the 2 r +
  // kBlurRowGroup source rows stays in L1 across the group's rows (a whole row per output row would stream the 2 r + 1
  // source rows from L2 for every output row).
  const int pad = blur_pad(r);  // row buffer columns on each side
  scratch.row.resize(w + 2 * pad + n, kBlurRowGroup);
  const int wv = (w + n - 1) / n * n;  // every pass covers whole vectors (rows are padded)
  const auto k0 = hn::Set(d, k[0]);
  // Four vectors per step: each output pixel is a chain of r dependent multiply-adds, and four independent chains
  // keep the FMA pipeline busy. The per-pixel order of operations is that of one vector at a time.
  const int step4 = 4 * n;
  std::array<const float*, 2 * kMaxRadius + kBlurRowGroup> rows{};  // source rows y - r .. y + group - 1 + r
  for (int y = y0; y < y1; y += kBlurRowGroup) {
    const int group = std::min(kBlurRowGroup, y1 - y);
    for (int j = 0; j < group + 2 * r; ++j) {
      const int yy = y - r + j;
      rows[static_cast<std::size_t>(j)] = src.row(yy >= 0 && yy < h ? yy : Reflect101(yy, h));
    }
    int x = 0;
    if (group == kBlurRowGroup && r >= 1) {
      // Full group: the source rows slide through registers (tap t + 1 of output row g reads the rows tap t read for
      // rows g + 1 and g - 1), so each tap loads two source vectors for four output rows instead of eight. Two
      // column vectors per step give eight independent multiply-add chains (one column where there are only 16
      // vector registers). Same operations per pixel, in the same order.
      static_assert(kBlurRowGroup == 4, "the sliding window below is written for four rows");
      const float* const* c = rows.data() + r;  // c[g]: centre of output row y + g
#if HWY_TARGET == HWY_AVX2 || HWY_TARGET == HWY_SSE4 || HWY_TARGET == HWY_SSSE3
      constexpr bool kTwoColumns = false;
#else
      constexpr bool kTwoColumns = true;
#endif
      if constexpr (kTwoColumns) {
        for (; x + 2 * n <= wv; x += 2 * n) {
          const int xb = x + n;
          auto a0 = hn::Mul(k0, hn::LoadU(d, c[0] + x)), a1 = hn::Mul(k0, hn::LoadU(d, c[1] + x));
          auto a2 = hn::Mul(k0, hn::LoadU(d, c[2] + x)), a3 = hn::Mul(k0, hn::LoadU(d, c[3] + x));
          auto b0 = hn::Mul(k0, hn::LoadU(d, c[0] + xb)), b1 = hn::Mul(k0, hn::LoadU(d, c[1] + xb));
          auto b2 = hn::Mul(k0, hn::LoadU(d, c[2] + xb)), b3 = hn::Mul(k0, hn::LoadU(d, c[3] + xb));
          // lo_g = row y + g - t, hi_g = row y + g + t (column x); plo/phi the same at column x + n
          auto lo0 = hn::LoadU(d, c[-1] + x), lo1 = hn::LoadU(d, c[0] + x);
          auto lo2 = hn::LoadU(d, c[1] + x), lo3 = hn::LoadU(d, c[2] + x);
          auto hi0 = hn::LoadU(d, c[1] + x), hi1 = hn::LoadU(d, c[2] + x);
          auto hi2 = hn::LoadU(d, c[3] + x), hi3 = hn::LoadU(d, c[4] + x);
          auto plo0 = hn::LoadU(d, c[-1] + xb), plo1 = hn::LoadU(d, c[0] + xb);
          auto plo2 = hn::LoadU(d, c[1] + xb), plo3 = hn::LoadU(d, c[2] + xb);
          auto phi0 = hn::LoadU(d, c[1] + xb), phi1 = hn::LoadU(d, c[2] + xb);
          auto phi2 = hn::LoadU(d, c[3] + xb), phi3 = hn::LoadU(d, c[4] + xb);
          for (int t = 1;; ++t) {
            const auto kt = hn::Set(d, k[t]);
            a0 = hn::MulAdd(kt, hn::Add(lo0, hi0), a0);
            a1 = hn::MulAdd(kt, hn::Add(lo1, hi1), a1);
            a2 = hn::MulAdd(kt, hn::Add(lo2, hi2), a2);
            a3 = hn::MulAdd(kt, hn::Add(lo3, hi3), a3);
            b0 = hn::MulAdd(kt, hn::Add(plo0, phi0), b0);
            b1 = hn::MulAdd(kt, hn::Add(plo1, phi1), b1);
            b2 = hn::MulAdd(kt, hn::Add(plo2, phi2), b2);
            b3 = hn::MulAdd(kt, hn::Add(plo3, phi3), b3);
            if (t == r) break;
            const float* below = c[-t - 1];
            const float* above = c[3 + t + 1];
            lo3 = lo2;
            lo2 = lo1;
            lo1 = lo0;
            lo0 = hn::LoadU(d, below + x);
            hi0 = hi1;
            hi1 = hi2;
            hi2 = hi3;
            hi3 = hn::LoadU(d, above + x);
            plo3 = plo2;
            plo2 = plo1;
            plo1 = plo0;
            plo0 = hn::LoadU(d, below + xb);
            phi0 = phi1;
            phi1 = phi2;
            phi2 = phi3;
            phi3 = hn::LoadU(d, above + xb);
          }
          hn::StoreU(a0, d, scratch.row.row(0) + pad + x);
          hn::StoreU(a1, d, scratch.row.row(1) + pad + x);
          hn::StoreU(a2, d, scratch.row.row(2) + pad + x);
          hn::StoreU(a3, d, scratch.row.row(3) + pad + x);
          hn::StoreU(b0, d, scratch.row.row(0) + pad + xb);
          hn::StoreU(b1, d, scratch.row.row(1) + pad + xb);
          hn::StoreU(b2, d, scratch.row.row(2) + pad + xb);
          hn::StoreU(b3, d, scratch.row.row(3) + pad + xb);
        }
      }
      for (; x < wv; x += n) {
        auto a0 = hn::Mul(k0, hn::LoadU(d, c[0] + x)), a1 = hn::Mul(k0, hn::LoadU(d, c[1] + x));
        auto a2 = hn::Mul(k0, hn::LoadU(d, c[2] + x)), a3 = hn::Mul(k0, hn::LoadU(d, c[3] + x));
        auto lo0 = hn::LoadU(d, c[-1] + x), lo1 = hn::LoadU(d, c[0] + x);
        auto lo2 = hn::LoadU(d, c[1] + x), lo3 = hn::LoadU(d, c[2] + x);
        auto hi0 = hn::LoadU(d, c[1] + x), hi1 = hn::LoadU(d, c[2] + x);
        auto hi2 = hn::LoadU(d, c[3] + x), hi3 = hn::LoadU(d, c[4] + x);
        for (int t = 1;; ++t) {
          const auto kt = hn::Set(d, k[t]);
          a0 = hn::MulAdd(kt, hn::Add(lo0, hi0), a0);
          a1 = hn::MulAdd(kt, hn::Add(lo1, hi1), a1);
          a2 = hn::MulAdd(kt, hn::Add(lo2, hi2), a2);
          a3 = hn::MulAdd(kt, hn::Add(lo3, hi3), a3);
          if (t == r) break;
          lo3 = lo2;
          lo2 = lo1;
          lo1 = lo0;
          lo0 = hn::LoadU(d, c[-t - 1] + x);
          hi0 = hi1;
          hi1 = hi2;
          hi2 = hi3;
          hi3 = hn::LoadU(d, c[3 + t + 1] + x);
        }
        hn::StoreU(a0, d, scratch.row.row(0) + pad + x);
        hn::StoreU(a1, d, scratch.row.row(1) + pad + x);
        hn::StoreU(a2, d, scratch.row.row(2) + pad + x);
        hn::StoreU(a3, d, scratch.row.row(3) + pad + x);
      }
    }
    for (; x + step4 <= wv; x += step4) {
      for (int g = 0; g < group; ++g) {
        const float* const* up = rows.data() + g + r;  // up[-t]: row y + g - t, up[t]: row y + g + t
        const float* centre = up[0];
        auto a0 = hn::Mul(k0, hn::LoadU(d, centre + x)), a1 = hn::Mul(k0, hn::LoadU(d, centre + x + n));
        auto a2 = hn::Mul(k0, hn::LoadU(d, centre + x + 2 * n)), a3 = hn::Mul(k0, hn::LoadU(d, centre + x + 3 * n));
        for (int t = 1; t <= r; ++t) {
          const float* u = up[-t] + x;
          const float* v = up[t] + x;
          const auto kt = hn::Set(d, k[t]);
          a0 = hn::MulAdd(kt, hn::Add(hn::LoadU(d, u), hn::LoadU(d, v)), a0);
          a1 = hn::MulAdd(kt, hn::Add(hn::LoadU(d, u + n), hn::LoadU(d, v + n)), a1);
          a2 = hn::MulAdd(kt, hn::Add(hn::LoadU(d, u + 2 * n), hn::LoadU(d, v + 2 * n)), a2);
          a3 = hn::MulAdd(kt, hn::Add(hn::LoadU(d, u + 3 * n), hn::LoadU(d, v + 3 * n)), a3);
        }
        float* tmp = scratch.row.row(g) + pad;
        hn::StoreU(a0, d, tmp + x);
        hn::StoreU(a1, d, tmp + x + n);
        hn::StoreU(a2, d, tmp + x + 2 * n);
        hn::StoreU(a3, d, tmp + x + 3 * n);
      }
    }
    for (; x < wv; x += n) {
      for (int g = 0; g < group; ++g) {
        const float* const* up = rows.data() + g + r;
        auto acc = hn::Mul(k0, hn::LoadU(d, up[0] + x));
        for (int t = 1; t <= r; ++t) {
          acc = hn::MulAdd(hn::Set(d, k[t]), hn::Add(hn::LoadU(d, up[-t] + x), hn::LoadU(d, up[t] + x)), acc);
        }
        hn::StoreU(acc, d, scratch.row.row(g) + pad + x);
      }
    }
    for (int g = 0; g < group; ++g) {
      float* tmp = scratch.row.row(g) + pad;  // tmp[-r .. w+r): the vertically blurred row with reflected ends
      const float* centre = rows[static_cast<std::size_t>(g + r)];
      const int yo = y + g;
      for (int t = 1; t <= r; ++t) {
        tmp[-t] = tmp[Reflect101(-t, w)];
        tmp[w - 1 + t] = tmp[Reflect101(w - 1 + t, w)];
      }
      float* o = dst.row(yo);
      float* gd = dog ? dog->row(yo) : nullptr;
      x = 0;
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
      if (r >= 1 && r <= kAlignedPassMaxRadius)
        x = kAlignedPasses[static_cast<std::size_t>(r)](tmp, k, wv, o, gd, centre);
#endif
      for (; x + step4 <= wv; x += step4) {
        const float* c = tmp + x;
        auto a0 = hn::Mul(k0, hn::LoadU(d, c)), a1 = hn::Mul(k0, hn::LoadU(d, c + n));
        auto a2 = hn::Mul(k0, hn::LoadU(d, c + 2 * n)), a3 = hn::Mul(k0, hn::LoadU(d, c + 3 * n));
        for (int t = 1; t <= r; ++t) {
          const auto kt = hn::Set(d, k[t]);
          a0 = hn::MulAdd(kt, hn::Add(hn::LoadU(d, c - t), hn::LoadU(d, c + t)), a0);
          a1 = hn::MulAdd(kt, hn::Add(hn::LoadU(d, c + n - t), hn::LoadU(d, c + n + t)), a1);
          a2 = hn::MulAdd(kt, hn::Add(hn::LoadU(d, c + 2 * n - t), hn::LoadU(d, c + 2 * n + t)), a2);
          a3 = hn::MulAdd(kt, hn::Add(hn::LoadU(d, c + 3 * n - t), hn::LoadU(d, c + 3 * n + t)), a3);
        }
        hn::StoreU(a0, d, o + x);
        hn::StoreU(a1, d, o + x + n);
        hn::StoreU(a2, d, o + x + 2 * n);
        hn::StoreU(a3, d, o + x + 3 * n);
        if (gd) {
          hn::StoreU(hn::Sub(a0, hn::LoadU(d, centre + x)), d, gd + x);
          hn::StoreU(hn::Sub(a1, hn::LoadU(d, centre + x + n)), d, gd + x + n);
          hn::StoreU(hn::Sub(a2, hn::LoadU(d, centre + x + 2 * n)), d, gd + x + 2 * n);
          hn::StoreU(hn::Sub(a3, hn::LoadU(d, centre + x + 3 * n)), d, gd + x + 3 * n);
        }
      }
      for (; x < wv; x += n) {
        auto acc = hn::Mul(k0, hn::LoadU(d, tmp + x));
        for (int t = 1; t <= r; ++t) {
          acc = hn::MulAdd(hn::Set(d, k[t]), hn::Add(hn::LoadU(d, tmp + x - t), hn::LoadU(d, tmp + x + t)), acc);
        }
        hn::StoreU(acc, d, o + x);
        if (gd) hn::StoreU(hn::Sub(acc, hn::LoadU(d, centre + x)), d, gd + x);
      }
    }
  }
}

void GaussianBlur(const Plane& src, Plane& dst, const GaussKernel& kernel, KernelScratch& scratch, Plane* dog) {
  dst.resize(src.width(), src.height());
  if (dog) dog->resize(src.width(), src.height());
  GaussianBlurRows(src, dst, kernel, scratch, dog, 0, src.height());
}

void SubtractRows(const Plane& a, const Plane& b, Plane& out, int y0, int y1) {
  const hn::ScalableTag<float> d;
  const int n = static_cast<int>(hn::Lanes(d));
  for (int y = y0; y < y1; ++y) {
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

// gradient_at for the lanes of a vector: the central differences at mid[0..lanes) (with the same columns of the rows
// above and below), magnitude and angle. One definition for every caller, so they all get the same bits.
template <class D, class V = hn::VFromD<D>>
HWY_INLINE void GradientAt(D d, const float* up, const float* mid, const float* dn, V& mag, V& ori) {
  const auto dx = hn::Sub(hn::LoadU(d, mid + 1), hn::LoadU(d, mid - 1));
  const auto dy = hn::Sub(hn::LoadU(d, up), hn::LoadU(d, dn));
  mag = hn::Sqrt(hn::MulAdd(dx, dx, hn::Mul(dy, dy)));
  ori = Atan2Positive(d, dy, dx);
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
    // In-layer neighbours first: few pixels are extrema of their 3x3, so most vectors stop here.
    auto hi = hn::Max(hn::LoadU(d, rows[4] + x - 1), hn::LoadU(d, rows[4] + x + 1));
    auto lo = hn::Min(hn::LoadU(d, rows[4] + x - 1), hn::LoadU(d, rows[4] + x + 1));
    for (int dx = -1; dx <= 1; ++dx) {
      const auto a = hn::LoadU(d, rows[3] + x + dx), b = hn::LoadU(d, rows[5] + x + dx);
      hi = hn::Max(hi, hn::Max(a, b));
      lo = hn::Min(lo, hn::Min(a, b));
    }
    auto is_max = hn::And(hn::Gt(v, zero), hn::Ge(v, hi));
    auto is_min = hn::And(hn::Lt(v, zero), hn::Le(v, lo));
    live = hn::And(live, hn::Or(is_max, is_min));
    if (hn::AllFalse(d, live)) continue;
    for (int i : {0, 1, 2, 6, 7, 8}) {
      for (int dx = -1; dx <= 1; ++dx) {
        const auto nb = hn::LoadU(d, rows[i] + x + dx);
        hi = hn::Max(hi, nb);
        lo = hn::Min(lo, nb);
      }
    }
    is_max = hn::And(hn::Gt(v, zero), hn::Ge(v, hi));
    is_min = hn::And(hn::Lt(v, zero), hn::Le(v, lo));
    live = hn::And(live, hn::Or(is_max, is_min));
    if (hn::AllFalse(d, live)) continue;
    alignas(64) float flags[64];  // up to 2048-bit vectors
    hn::StoreU(hn::IfThenElseZero(live, hn::Set(d, 1.f)), d, flags);
    for (int i = 0; i < n; ++i) {
      if (flags[i] != 0.f) xs.push_back(x + i);
    }
  }
}

void FindExtremaLayersRow(const Plane* dog, int layers, int y, int x0, int x1, float threshold, std::vector<int>* xs) {
  // Per vector of columns, planes in order: plane p's 3x3 maximum and minimum (its centre included, which leaves
  // "v >= every neighbour" unchanged) are taken once and kept for layers p - 1, p and p + 1, instead of each layer
  // loading its three planes' 27 values.
  const hn::ScalableTag<float> d;
  const int n = static_cast<int>(hn::Lanes(d));
  const auto thr = hn::Set(d, threshold);
  const auto zero = hn::Zero(d);
  alignas(64) float flags[64];  // up to 2048-bit vectors
  using V = hn::VFromD<decltype(d)>;
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
  // From a 16-aligned column: each row's x - 1 and x + 1 neighbours come from aligned vectors by valignd (as the
  // blur's horizontal pass) instead of loads that straddle cache lines. Lanes left of x0 are masked out.
  const int start = x0 / n * n;
  auto row3 = [&](const float* p, V& left, V& centre, V& right) {
    centre = hn::Load(d, p);
    left = V{ShiftedLeft<1>(hn::Load(d, p - n).raw, centre.raw)};
    right = V{ShiftedRight<1>(centre.raw, hn::Load(d, p + n).raw)};
  };
#else
  const int start = x0;
  auto row3 = [&](const float* p, V& left, V& centre, V& right) {
    left = hn::LoadU(d, p - 1);
    centre = hn::LoadU(d, p);
    right = hn::LoadU(d, p + 1);
  };
#endif
  for (int x = start; x < x1; x += n) {
    auto in_range = hn::FirstN(d, static_cast<std::size_t>(x1 - x));
    if (x < x0) in_range = hn::AndNot(hn::FirstN(d, static_cast<std::size_t>(x0 - x)), in_range);
    auto plane_max = [&](int p, V& hi, V& lo) {
      V l, c, r;
      row3(dog[p].row(y) + x, l, c, r);
      hi = hn::Max(hn::Max(l, r), c);
      lo = hn::Min(hn::Min(l, r), c);
      for (int dy : {-1, 1}) {
        row3(dog[p].row(y + dy) + x, l, c, r);
        hi = hn::Max(hi, hn::Max(hn::Max(l, c), r));
        lo = hn::Min(lo, hn::Min(hn::Min(l, c), r));
      }
    };
    auto hi0 = zero, lo0 = zero, hi1 = zero, lo1 = zero, hi2 = zero, lo2 = zero;
    plane_max(0, hi0, lo0);
    plane_max(1, hi1, lo1);
    for (int l = 1; l <= layers; ++l) {
      plane_max(l + 1, hi2, lo2);
      const auto v = hn::LoadU(d, dog[l].row(y) + x);
      const auto hi = hn::Max(hn::Max(hi0, hi1), hi2), lo = hn::Min(hn::Min(lo0, lo1), lo2);
      const auto is_max = hn::And(hn::Gt(v, zero), hn::Ge(v, hi));
      const auto is_min = hn::And(hn::Lt(v, zero), hn::Le(v, lo));
      const auto live = hn::And(hn::And(hn::Gt(hn::Abs(v), thr), in_range), hn::Or(is_max, is_min));
      if (!hn::AllFalse(d, live)) {
        hn::StoreU(hn::IfThenElseZero(live, hn::Set(d, 1.f)), d, flags);
        for (int i = 0; i < n; ++i) {
          if (flags[i] != 0.f) xs[l - 1].push_back(x + i);
        }
      }
      hi0 = hi1;
      lo0 = lo1;
      hi1 = hi2;
      lo1 = lo2;
    }
  }
}

// descriptor_row_span for every window row i0..i1 at once, a vector of rows at a time, with the same float operations
// (so the same spans): writes j_lo, j_hi (as floats) per row from index 0; an empty row gets j_lo > j_hi. The scalar
// version's 4 dependent divisions per row were ~5 % of a single-octave call.
void DescriptorRowSpans(const DescriptorGeometry& g, float* j_lo, float* j_hi) {
  const hn::ScalableTag<float> d;
  const int n = static_cast<int>(hn::Lanes(d));
  const int rows = g.i1 - g.i0 + 1;
  if (std::abs(g.cos_t) < 1e-12f || std::abs(g.sin_t) < 1e-12f) {  // degenerate slopes: the scalar branches
    for (int k = 0; k < rows; ++k) {
      int lo = 0, hi = 0;
      const bool any = descriptor_row_span(g, g.i0 + k, lo, hi);
      j_lo[k] = any ? static_cast<float>(lo) : 1.f;
      j_hi[k] = any ? static_cast<float>(hi) : 0.f;
    }
    return;
  }
  constexpr float half = kDescWidth / 2 + 0.5f;
  const auto plus_half = hn::Set(d, half), minus_half = hn::Set(d, -half);
  const auto lo0 = hn::Set(d, static_cast<float>(g.j0) - g.fx), hi0 = hn::Set(d, static_cast<float>(g.j1) - g.fx);
  const auto cos_t = hn::Set(d, g.cos_t), sin_t = hn::Set(d, g.sin_t), fx = hn::Set(d, g.fx), fy = hn::Set(d, g.fy);
  const auto j0 = hn::Set(d, static_cast<float>(g.j0)), j1 = hn::Set(d, static_cast<float>(g.j1));
  const auto one = hn::Set(d, 1.f);
  for (int k = 0; k < rows; k += n) {
    const auto di = hn::Sub(hn::Iota(d, static_cast<float>(g.i0 + k)), fy);
    auto lo = lo0, hi = hi0;
    auto clip = [&](decltype(cos_t) slope, decltype(cos_t) offset) {
      const auto a = hn::Div(hn::Sub(minus_half, offset), slope), b = hn::Div(hn::Sub(plus_half, offset), slope);
      const auto swap = hn::Gt(a, b);
      lo = hn::Max(lo, hn::IfThenElse(swap, b, a));
      hi = hn::Min(hi, hn::IfThenElse(swap, a, b));
    };
    clip(cos_t, hn::Mul(hn::Neg(di), sin_t));  // c_rot = dj cos - di sin
    clip(sin_t, hn::Mul(di, cos_t));           // r_rot = dj sin + di cos
    // While lo <= hi both lie within [j0 - fx, j1 - fx], so these whole numbers are exact in float.
    const auto jl = hn::Max(j0, hn::Sub(hn::Floor(hn::Add(lo, fx)), one));
    const auto jh = hn::Min(j1, hn::Add(hn::Ceil(hn::Add(hi, fx)), one));
    const auto empty = hn::Lt(hi, lo);
    hn::StoreU(hn::IfThenElse(empty, one, jl), d, j_lo + k);
    hn::StoreU(hn::IfThenElse(empty, hn::Zero(d), jh), d, j_hi + k);
  }
}

void DescriptorAccumulate(const Plane& img, const DescriptorGeometry& g, DescriptorScratch& scratch, float* hist) {
  // The spatial part of the trilinear interpolation is deferred. Each sample adds, into its base cell (r0, c0) only,
  // four quantities per orientation bin: A = m, B = m rf, C = m cf, D = m rf cf (times the orientation weight); the
  // four cells' weights m (1 - rf)(1 - cf), m (1 - rf) cf, m rf (1 - cf), m rf cf are recombined from them once per
  // window (cell (r, c) = A - B - C + D of its own base, C - D of its left, B - D of its upper, D of its upper-left
  // neighbour). A base cell's 4 x 8 values are 32 contiguous floats, so with 16-lane vectors a sample is two aligned
  // read-modify-writes instead of four 8-lane ones.
  // Two passes per window row. First, a vector of samples at a time: bin coordinates and the four quantities without
  // the orientation weight. Second, per sample, a vector over the group: the orientation interpolation max(0, 1 -
  // circular distance to each of the 8 bins) for all bins at once, times the quantities. Orientation bins are
  // circular in this layout, so no guard bins.
  const hn::ScalableTag<float> d;
  const int n = static_cast<int>(hn::Lanes(d));
  constexpr float kTwoPi = 2.f * std::numbers::pi_v<float>;
  constexpr int kPrefetchRows = 3;
  constexpr int kBase = kDescWidth + 1;  // base cell rows / columns: r0, c0 in [-1, kDescWidth - 1]
  constexpr int kGroup = 4 * kDescBins;  // floats per base cell: A, B, C, D x 8 bins
  constexpr int kLen = kBase * kBase * kGroup;
  constexpr int kCopies = 8;
  const int span = 2 * g.radius + 1;
  const int stride = span + n;
  scratch.samples.resize(4 * stride, 2);
  float* quads = scratch.samples.row(0);  // sample k's A, B, C, D weights at 4k .. 4k + 3
  float* obins = scratch.samples.row(1);  // orientation bin in [0, 8]
  float* cells = obins + stride;          // first float of the sample's base cell group
  float* span_lo = obins + 2 * stride;    // columns of window row i0 + k: span_lo[k] .. span_hi[k]
  float* span_hi = obins + 3 * stride;
  DescriptorRowSpans(g, span_lo, span_hi);
  // Neighbouring samples mostly hit the same base cell: spreading them over histogram copies breaks the
  // load-add-store dependency chains. Fixed assignment (sample k -> copy k % kCopies) keeps results deterministic.
  alignas(128) float copies[kCopies * kLen] = {};
  const auto cos_t = hn::Set(d, g.cos_t), sin_t = hn::Set(d, g.sin_t);
  const auto bins_per_rad = hn::Set(d, static_cast<float>(kDescBins) / kTwoPi);
  const auto angle = hn::Set(d, g.angle);
  const auto offset = hn::Set(d, kDescWidth / 2 - 0.5f);
  const auto minus_one = hn::Set(d, -1.f), width = hn::Set(d, static_cast<float>(kDescWidth));
  const auto width_minus_one = hn::Set(d, static_cast<float>(kDescWidth - 1));
  const auto bins = hn::Set(d, static_cast<float>(kDescBins)), zero = hn::Zero(d), one = hn::Set(d, 1.f);
  const auto base_floats = hn::Set(d, static_cast<float>(kBase * kGroup)),
             group = hn::Set(d, static_cast<float>(kGroup));
  // Group side: at most 32 lanes (one group). Lane l of chunk c holds bin (c nh + l) % 8 of quantity (c nh + l) / 8.
  const hn::CappedTag<float, kGroup> dh;
  const hn::RebindToSigned<decltype(dh)> dhi;
  const int nh = static_cast<int>(hn::Lanes(dh));
  const int chunks = kGroup / nh;
  const auto h_bins = hn::Set(dh, static_cast<float>(kDescBins)), h_one = hn::Set(dh, 1.f);
  const auto h_zero = hn::Zero(dh);
  const auto bin_mask = hn::Set(dhi, kDescBins - 1);
  const float* wcol = scratch.weights_col.data() + g.radius;
  for (int i = g.i0; i <= g.i1; ++i) {
    const int j_lo = static_cast<int>(span_lo[i - g.i0]), j_hi = static_cast<int>(span_hi[i - g.i0]);
    if (j_lo > j_hi) continue;
    const float di = static_cast<float>(i) - g.fy;
    const auto base_c = hn::Set(d, -di * g.sin_t), base_r = hn::Set(d, di * g.cos_t);
    const float* mid = img.row(g.py + i) + g.px;
    const float* up = img.row(g.py + i - 1) + g.px;
    const float* dn = img.row(g.py + i + 1) + g.px;
    const auto wr = hn::Set(d, scratch.weights_row[static_cast<std::size_t>(i + g.radius)]);
    const int count = j_hi - j_lo + 1;
    if (i + kPrefetchRows <= g.i1) {
      // Window rows are far apart in the image (cache misses the hardware prefetcher does not foresee): ask for a
      // later row's span (the row below it: its central differences) while this one is computed.
      const float* next = img.row(g.py + i + kPrefetchRows + 1) + g.px;
      for (int j = j_lo - 1; j <= j_hi + 16; j += 16) hwy::Prefetch(next + j);
    }
    for (int k = 0; k < count; k += n) {
      const int j = j_lo + k;
      const auto dj = hn::Iota(d, static_cast<float>(j) - g.fx);
      const auto rbin = hn::Add(hn::MulAdd(dj, sin_t, base_r), offset);
      const auto cbin = hn::Add(hn::MulAdd(dj, cos_t, base_c), offset);
      const auto inside = hn::And(hn::And(hn::Gt(rbin, minus_one), hn::Lt(rbin, width)),
                                  hn::And(hn::Gt(cbin, minus_one), hn::Lt(cbin, width)));
      const auto live = hn::And(inside, hn::FirstN(d, static_cast<std::size_t>(count - k)));
      hn::VFromD<decltype(d)> grad, grad_angle;
      GradientAt(d, up + j, mid + j, dn + j, grad, grad_angle);
      const auto m = hn::IfThenElseZero(live, hn::Mul(hn::Mul(grad, wr), hn::LoadU(d, wcol + j)));
      auto obin = hn::Mul(hn::Sub(grad_angle, angle), bins_per_rad);
      obin = hn::IfThenElse(hn::Lt(obin, zero), hn::Add(obin, bins), obin);
      auto r0 = hn::Floor(rbin), c0 = hn::Floor(cbin);
      const auto rf = hn::Sub(rbin, r0), cf = hn::Sub(cbin, c0);
      // Dead lanes carry weight 0 but must still index inside the histogram.
      r0 = hn::Min(hn::Max(r0, minus_one), width_minus_one);
      c0 = hn::Min(hn::Max(c0, minus_one), width_minus_one);
      const auto cell = hn::MulAdd(hn::Add(r0, one), base_floats, hn::Mul(hn::Add(c0, one), group));
      const auto m_r = hn::Mul(m, rf);
      hn::StoreInterleaved4(m, m_r, hn::Mul(m, cf), hn::Mul(m_r, cf), d, quads + 4 * k);
      hn::StoreU(obin, d, obins + k);
      hn::StoreU(cell, d, cells + k);
    }
    // A sample of zero weight adds exactly +0 to sums that are >= +0 (every weight is >= 0): the dead samples at both
    // ends of the row (the span's margin columns, outside the rotated window) are left out, and sample k keeps its
    // copy, so the sums are the same.
    int k_end = count;
    while (k_end > 0 && quads[4 * (k_end - 1)] == 0.f) --k_end;
    int k_begin = 0;
    while (k_begin < k_end && quads[4 * k_begin] == 0.f) ++k_begin;
    for (int k = k_begin; k < k_end; ++k) {
      float* h = copies + (k % kCopies) * kLen + static_cast<int>(cells[k]);
      const auto ob = hn::Set(dh, obins[k]);
      const float* q = quads + 4 * k;
      for (int c = 0; c < chunks; ++c) {
        const auto lane = hn::Iota(dhi, c * nh);
        const auto t = hn::Abs(hn::Sub(hn::ConvertTo(dh, hn::And(lane, bin_mask)), ob));
        const auto ow = hn::Max(h_zero, hn::Sub(h_one, hn::Min(t, hn::Sub(h_bins, t))));
        // Up to 8 lanes a chunk is one quantity (a broadcast); wider, the quantities are spread over the lanes.
        const auto qv = nh <= kDescBins ? hn::Set(dh, q[c * nh / kDescBins])
                                        : hn::TableLookupLanes(hn::LoadDup128(dh, q),
                                                               hn::IndicesFromVec(dh, hn::ShiftRight<3>(lane)));
        float* p = h + c * nh;
        hn::Store(hn::MulAdd(ow, qv, hn::Load(dh, p)), dh, p);
      }
    }
  }
  // Sum the copies, then recombine each cell's bilinear weights from its own and its neighbours' base groups, into the
  // caller's layout (kDescBins + 2 bins per cell; the guard cells and bins stay 0 here).
  alignas(128) float sum[kLen];
  for (int s = 0; s < kLen; s += nh) {
    auto v = hn::Load(dh, copies + s);
    for (int c = 1; c < kCopies; ++c) v = hn::Add(v, hn::Load(dh, copies + c * kLen + s));
    hn::Store(v, dh, sum + s);
  }
  constexpr int kA = 0, kB = kDescBins, kC = 2 * kDescBins, kD = 3 * kDescBins;
  for (int r = 0; r < kDescWidth; ++r) {
    for (int c = 0; c < kDescWidth; ++c) {
      const float* own = sum + ((r + 1) * kBase + (c + 1)) * kGroup;
      const float* left = sum + ((r + 1) * kBase + c) * kGroup;
      const float* up = sum + (r * kBase + (c + 1)) * kGroup;
      const float* diag = sum + (r * kBase + c) * kGroup;
      float* out = hist + ((r + 1) * (kDescWidth + 2) + (c + 1)) * (kDescBins + 2);
      for (int b = 0; b < kDescBins; ++b) {
        out[b] += ((own[kA + b] - own[kB + b]) - (own[kC + b] - own[kD + b])) + (left[kC + b] - left[kD + b]) +
                  ((up[kB + b] - up[kD + b]) + diag[kD + b]);
      }
    }
  }
}

void OrientationHistogram(const Plane& img, const OrientationWindow& win, float* hist) {
  // Weights and bins a vector of samples at a time, then a scalar add per sample into 4 histogram copies: a
  // gradient's neighbours mostly share its bin, and one copy would chain every add on the previous one's store.
  // Fixed assignment (sample k -> copy k % 4) keeps the result deterministic.
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  const int n = static_cast<int>(hn::Lanes(d));
  constexpr int kBins = kOrientationBins;
  constexpr int kSpan = 2 * kMaxOrientationRadius + 1;
  constexpr float kTwoPi = 2.f * std::numbers::pi_v<float>;
  constexpr int kPrefetchRows = 4;
  alignas(64) float weights[kSpan + 64];
  alignas(64) std::int32_t bins[kSpan + 64];
  float copies[4 * kBins] = {};
  const auto bins_per_rad = hn::Set(d, static_cast<float>(kBins) / kTwoPi), half = hn::Set(d, 0.5f);
  const auto wrap = hn::Set(di, kBins), last = hn::Set(di, kBins - 1);
  const int count = win.x1 - win.x0 + 1;
  const float* wx = win.wtab + win.x0 - win.c + win.rad;
  for (int y = win.y0; y <= win.y1; ++y) {
    const float* mid = img.row(y) + win.x0;
    const float* up = img.row(y - 1) + win.x0;
    const float* dn = img.row(y + 1) + win.x0;
    if (y + kPrefetchRows <= win.y1) {
      // The window's rows are an image row apart, a stride the hardware prefetcher does not follow: without this
      // most of the histogram's time is spent waiting for them (the row below a later row: its central differences).
      const float* next = img.row(y + kPrefetchRows + 1) + win.x0;
      for (int k = -1; k < count + 16; k += 16) hwy::Prefetch(next + k);
    }
    const auto wy = hn::Set(d, win.wtab[y - win.r + win.rad]);
    for (int k = 0; k < count; k += n) {
      // Lanes past the window read padding (or the next columns) and are never added.
      hn::VFromD<decltype(d)> m, o;
      GradientAt(d, up + k, mid + k, dn + k, m, o);
      hn::Store(hn::Mul(hn::Mul(wy, hn::LoadU(d, wx + k)), m), d, weights + k);
      auto b = hn::ConvertTo(di, hn::MulAdd(bins_per_rad, o, half));  // o >= 0: truncation rounds
      b = hn::IfThenElse(hn::Gt(b, last), hn::Sub(b, wrap), b);
      hn::Store(b, di, bins + k);
    }
    int k = 0;
    for (; k + 4 <= count; k += 4) {
      copies[bins[k]] += weights[k];
      copies[kBins + bins[k + 1]] += weights[k + 1];
      copies[2 * kBins + bins[k + 2]] += weights[k + 2];
      copies[3 * kBins + bins[k + 3]] += weights[k + 3];
    }
    for (; k < count; ++k) copies[(k & 3) * kBins + bins[k]] += weights[k];
  }
  for (int b = 0; b < kBins; ++b)
    hist[b] += (copies[b] + copies[kBins + b]) + (copies[2 * kBins + b] + copies[3 * kBins + b]);
}

}  // namespace rangesift::sift::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace rangesift::sift {

HWY_EXPORT(U8ToFloatRows);
HWY_EXPORT(Upsample2xRows);
HWY_EXPORT(Downsample2x);
HWY_EXPORT(GaussianBlur);
HWY_EXPORT(GaussianBlurRows);
HWY_EXPORT(SubtractRows);
HWY_EXPORT(FindExtremaRow);
HWY_EXPORT(FindExtremaLayersRow);
HWY_EXPORT(DescriptorAccumulate);
HWY_EXPORT(OrientationHistogram);

namespace {
// Thin wrappers: HWY_DYNAMIC_DISPATCH resolves the best compiled target for
// this CPU on first use.
void u8_to_float_rows(const std::uint8_t* src, std::ptrdiff_t stride, Plane& dst, int y0, int y1) {
  HWY_DYNAMIC_DISPATCH(U8ToFloatRows)(src, stride, dst, y0, y1);
}
void upsample2x_rows(const Plane& src, Plane& dst, KernelScratch& scratch, int y0, int y1) {
  HWY_DYNAMIC_DISPATCH(Upsample2xRows)(src, dst, scratch, y0, y1);
}
void downsample2x(const Plane& src, Plane& dst) { HWY_DYNAMIC_DISPATCH(Downsample2x)(src, dst); }
void gaussian_blur(const Plane& src, Plane& dst, const GaussKernel& kernel, KernelScratch& scratch, Plane* dog) {
  HWY_DYNAMIC_DISPATCH(GaussianBlur)(src, dst, kernel, scratch, dog);
}
void gaussian_blur_rows(const Plane& src, Plane& dst, const GaussKernel& kernel, KernelScratch& scratch, Plane* dog,
                        int y0, int y1) {
  HWY_DYNAMIC_DISPATCH(GaussianBlurRows)(src, dst, kernel, scratch, dog, y0, y1);
}
void subtract_rows(const Plane& a, const Plane& b, Plane& out, int y0, int y1) {
  HWY_DYNAMIC_DISPATCH(SubtractRows)(a, b, out, y0, y1);
}
void find_extrema_row(const Plane& prev, const Plane& cur, const Plane& next, int y, int x0, int x1, float threshold,
                      std::vector<int>& xs) {
  HWY_DYNAMIC_DISPATCH(FindExtremaRow)
  (prev, cur, next, y, x0, x1, threshold, xs);
}
void find_extrema_layers_row(const Plane* dog, int layers, int y, int x0, int x1, float threshold,
                             std::vector<int>* xs) {
  HWY_DYNAMIC_DISPATCH(FindExtremaLayersRow)(dog, layers, y, x0, x1, threshold, xs);
}
void descriptor_accumulate(const Plane& img, const DescriptorGeometry& g, DescriptorScratch& scratch, float* hist) {
  HWY_DYNAMIC_DISPATCH(DescriptorAccumulate)(img, g, scratch, hist);
}
void orientation_histogram(const Plane& img, const OrientationWindow& win, float* hist) {
  HWY_DYNAMIC_DISPATCH(OrientationHistogram)(img, win, hist);
}
}  // namespace

const Kernels& simd_kernels() {
  static constexpr Kernels kSimd{
      u8_to_float_rows, upsample2x_rows,         downsample2x,          gaussian_blur,         subtract_rows,
      find_extrema_row, find_extrema_layers_row, descriptor_accumulate, orientation_histogram, gaussian_blur_rows};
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
