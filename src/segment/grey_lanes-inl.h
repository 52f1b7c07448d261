// OpenCV's fixed-point BGR -> grey on one vector of pixels, shared by the grey row conversion (grey_simd.cpp) and the
// fused grey + area shrink (grey_area_simd.cpp), so both stay bit-identical to grey_of(). A Highway per-target
// header: each including file's foreach_target pass includes it once per target.
#if defined(RANGESIFT_SEGMENT_GREY_LANES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef RANGESIFT_SEGMENT_GREY_LANES_INL_H_
#undef RANGESIFT_SEGMENT_GREY_LANES_INL_H_
#else
#define RANGESIFT_SEGMENT_GREY_LANES_INL_H_
#endif

#include <cstdint>

#include "hwy/highway.h"
#include "segment/grey_simd.hpp"

HWY_BEFORE_NAMESPACE();
namespace rangesift::segment::HWY_NAMESPACE {

// Grey of the Lanes(d32) pixels at `bgr`, one int32 lane each (0..255). Integer lanes: Highway 1.0's MulAdd is
// float-only.
template <class D32>
HWY_INLINE hwy::HWY_NAMESPACE::Vec<D32> GreyLanes(D32 d32, const std::uint8_t* bgr) {
  namespace hn = hwy::HWY_NAMESPACE;
  const hn::Rebind<std::uint8_t, D32> d8;
  hn::Vec<decltype(d8)> b, g, r;
  hn::LoadInterleaved3(d8, bgr, b, g, r);
  const auto sum =
      hn::Add(hn::Add(hn::Mul(hn::PromoteTo(d32, b), hn::Set(d32, kGreyB)),
                      hn::Mul(hn::PromoteTo(d32, g), hn::Set(d32, kGreyG))),
              hn::Add(hn::Mul(hn::PromoteTo(d32, r), hn::Set(d32, kGreyR)), hn::Set(d32, 1 << (kGreyShift - 1))));
  return hn::ShiftRight<kGreyShift>(sum);
}

}  // namespace rangesift::segment::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // per-target include guard
