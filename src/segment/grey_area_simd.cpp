// The two steps of GreyAreaShrink (grey_area_shrink.hpp), once per SIMD target (Highway foreach_target, dispatched
// at run time). Vertical: BGR -> OpenCV's fixed-point grey and a weighted add into int32 accumulator rows, the colour
// row read once even when it straddles two destination rows. Horizontal: one destination row from its accumulator
// row, a lane per destination cell (gathered taps, float multiply then add: no FMA, so the scalar reference's order
// and rounding are the same on every target; this file is built with -ffp-contract=off).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "segment/grey_area_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
//
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "hwy/highway.h"
#include "segment/grey_area_shrink.hpp"
#include "segment/grey_lanes-inl.h"
#include "segment/grey_simd.hpp"

#ifndef RANGESIFT_GREY_AREA_SCALAR_CELL
#define RANGESIFT_GREY_AREA_SCALAR_CELL
namespace rangesift::segment::detail {
// One destination cell, scalar: the same operations in the same order as one SIMD lane.
inline std::uint8_t horizontal_cell(const std::int32_t* acc, std::int32_t first, const float* w, std::size_t stride,
                                    std::size_t taps, float post, bool quarter) {
  float s = 0.f;
  for (std::size_t k = 0; k < taps; ++k)
    s = s + static_cast<float>(acc[first + static_cast<std::int32_t>(k)]) * w[k * stride];
  std::int32_t q;
  if (quarter) {
    q = (static_cast<std::int32_t>(s) + 2) >> 2;
  } else {
    const float v = std::nearbyint(s * post);  // half to even, like NearestInt (and cvRound)
    q = v > 255.f ? 255 : static_cast<std::int32_t>(v);
  }
  return static_cast<std::uint8_t>(std::clamp(q, 0, 255));
}
}  // namespace rangesift::segment::detail
#endif

HWY_BEFORE_NAMESPACE();
namespace rangesift::segment::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <bool kTwo>
void Accumulate(const std::uint8_t* bgr, std::size_t width, std::int32_t w0, std::int32_t* acc0, std::int32_t w1,
                std::int32_t* acc1) {
  const hn::ScalableTag<std::int32_t> d32;
  const std::size_t n = hn::Lanes(d32);
  const auto v0 = hn::Set(d32, w0), v1 = hn::Set(d32, w1);
  std::size_t x = 0;
  for (; x + n <= width; x += n) {
    const auto grey = GreyLanes(d32, bgr + 3 * x);
    hn::StoreU(hn::Add(hn::LoadU(d32, acc0 + x), hn::Mul(grey, v0)), d32, acc0 + x);
    if constexpr (kTwo) hn::StoreU(hn::Add(hn::LoadU(d32, acc1 + x), hn::Mul(grey, v1)), d32, acc1 + x);
  }
  for (; x < width; ++x) {
    const std::int32_t grey = grey_of(bgr[3 * x], bgr[3 * x + 1], bgr[3 * x + 2]);
    acc0[x] += grey * w0;
    if constexpr (kTwo) acc1[x] += grey * w1;
  }
}

void AccumulateGreyRow(const std::uint8_t* bgr, std::size_t width, std::int32_t w0, std::int32_t* acc0, std::int32_t w1,
                       std::int32_t* acc1) {
  if (acc1 != nullptr) {
    Accumulate<true>(bgr, width, w0, acc0, w1, acc1);
  } else {
    Accumulate<false>(bgr, width, w0, acc0, w1, acc1);
  }
}

void HorizontalRow(const std::int32_t* acc, const std::int32_t* first, const float* w, std::size_t taps,
                   std::size_t cells, float post, bool quarter, std::uint8_t* out) {
  const hn::ScalableTag<float> df;
  const hn::RebindToSigned<decltype(df)> di;
  const hn::Rebind<std::uint8_t, decltype(di)> d8;
  const std::size_t n = hn::Lanes(df);
  const auto vpost = hn::Set(df, post);
  const auto two = hn::Set(di, 2);
  std::size_t d = 0;
  for (; d + n <= cells; d += n) {
    const auto idx = hn::LoadU(di, first + d);
    auto s = hn::Zero(df);
    for (std::size_t k = 0; k < taps; ++k) {
      const auto a =
          hn::ConvertTo(df, hn::GatherIndex(di, acc, hn::Add(idx, hn::Set(di, static_cast<std::int32_t>(k)))));
      s = hn::Add(s, hn::Mul(a, hn::LoadU(df, w + k * cells + d)));
    }
    const auto q = quarter ? hn::ShiftRight<2>(hn::Add(hn::ConvertTo(di, s), two)) : hn::NearestInt(hn::Mul(s, vpost));
    hn::StoreU(hn::DemoteTo(d8, q), d8, out + d);  // saturating: clamps to 0..255
  }
  for (; d < cells; ++d) out[d] = detail::horizontal_cell(acc, first[d], w + d, cells, taps, post, quarter);
}

}  // namespace rangesift::segment::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace rangesift::segment {
HWY_EXPORT(AccumulateGreyRow);
HWY_EXPORT(HorizontalRow);

void horizontal_grey_row(const std::int32_t* acc, const std::int32_t* first, const float* w, std::size_t taps,
                         std::size_t cells, float post, bool quarter, std::uint8_t* out, bool scalar_reference) {
  if (scalar_reference) {
    for (std::size_t d = 0; d < cells; ++d)
      out[d] = detail::horizontal_cell(acc, first[d], w + d, cells, taps, post, quarter);
    return;
  }
  HWY_DYNAMIC_DISPATCH(HorizontalRow)(acc, first, w, taps, cells, post, quarter, out);
}

void accumulate_grey_row(const std::uint8_t* bgr, std::size_t width, std::int32_t w0, std::int32_t* acc0,
                         std::int32_t w1, std::int32_t* acc1, bool scalar_reference) {
  if (scalar_reference) {
    for (std::size_t x = 0; x < width; ++x) {
      const std::int32_t grey = grey_of(bgr[3 * x], bgr[3 * x + 1], bgr[3 * x + 2]);
      acc0[x] += grey * w0;
      if (acc1 != nullptr) acc1[x] += grey * w1;
    }
    return;
  }
  HWY_DYNAMIC_DISPATCH(AccumulateGreyRow)(bgr, width, w0, acc0, w1, acc1);
}
}  // namespace rangesift::segment
#endif
