// BGR -> grey with OpenCV 4.x's fixed-point weights, once per SIMD target (Highway foreach_target, dispatched at run
// time). The rescaler converts every colour segment (whole 1296x964 frames' worth): the scalar loop's stride-3
// loads were most of the stage's time.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "segment/grey_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
//
#include <cstddef>
#include <cstdint>

#include "hwy/highway.h"
#include "segment/grey_lanes-inl.h"
#include "segment/grey_simd.hpp"

HWY_BEFORE_NAMESPACE();
namespace rangesift::segment::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void BgrToGreyRow(const std::uint8_t* bgr, std::uint8_t* grey, std::size_t width) {
  const hn::ScalableTag<std::int32_t> d32;
  const hn::Rebind<std::uint8_t, decltype(d32)> d8;
  const std::size_t n = hn::Lanes(d32);
  std::size_t x = 0;
  for (; x + n <= width; x += n) hn::StoreU(hn::DemoteTo(d8, GreyLanes(d32, bgr + 3 * x)), d8, grey + x);
  for (; x < width; ++x) grey[x] = grey_of(bgr[3 * x], bgr[3 * x + 1], bgr[3 * x + 2]);
}

}  // namespace rangesift::segment::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace rangesift::segment {
HWY_EXPORT(BgrToGreyRow);

void bgr_to_grey_row(const std::uint8_t* bgr, std::uint8_t* grey, std::size_t width) {
  HWY_DYNAMIC_DISPATCH(BgrToGreyRow)(bgr, grey, width);
}
}  // namespace rangesift::segment
#endif
