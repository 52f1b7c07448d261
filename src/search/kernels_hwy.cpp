// Highway kernels (compiled once per SIMD target, dispatched at run time): the portable dot-product tile, the
// top-2 update every kernel shares, and the pair distance hnswlib calls.
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "search/kernels.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "search/kernels_hwy.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace rangesift::search::kernel {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Portable tile on the packed layout. Without an 8-bit dot product, bytes are split into even/odd halves of 16-bit
// lanes; a 16-bit product of two bytes (<= 65025) is exact, and both products of a 32-bit lane belong to one row.
void DotTileHwy(const TileInput& in, std::int32_t* dots) {
#if HWY_TARGET == HWY_SCALAR
  dot_tile_scalar(in, dots);
#else
  const hn::CappedTag<std::uint32_t, kBlockRows> d32;
  const hn::Repartition<std::uint16_t, decltype(d32)> d16;
  const std::size_t n = hn::Lanes(d32);
  if (kBlockRows % n != 0) {
    dot_tile_scalar(in, dots);
    return;
  }
  const auto low8 = hn::Set(d16, 0x00FF);
  const auto low16 = hn::Set(d32, 0xFFFFu);
  // Four named accumulators (SVE vectors cannot live in arrays), four queries per pass.
  for (std::size_t r0 = 0; r0 < kTileRows; r0 += n) {
    const std::uint8_t* block = in.packed + (r0 / kBlockRows) * kBlockBytes + (r0 % kBlockRows) * 4;
    for (std::size_t q0 = 0; q0 < kTileQueries; q0 += 4) {
      auto a0 = hn::Zero(d32), a1 = hn::Zero(d32), a2 = hn::Zero(d32), a3 = hn::Zero(d32);
      for (std::size_t k4 = 0; k4 < kDims / 4; ++k4) {
        const auto v = hn::BitCast(
            d16, hn::LoadU(d32, reinterpret_cast<const std::uint32_t*>(block + k4 * kBlockRows * 4)));
        const auto ve = hn::And(v, low8);
        const auto vo = hn::ShiftRight<8>(v);
        auto step = [&](std::size_t q, auto acc) {
          const std::uint8_t* qb = in.queries + q * kDims + k4 * 4;
          const auto qe = hn::BitCast(d16, hn::Set(d32, std::uint32_t{qb[0]} | std::uint32_t{qb[2]} << 16));
          const auto qo = hn::BitCast(d16, hn::Set(d32, std::uint32_t{qb[1]} | std::uint32_t{qb[3]} << 16));
          const auto pe = hn::BitCast(d32, hn::Mul(ve, qe));
          const auto po = hn::BitCast(d32, hn::Mul(vo, qo));
          const auto lo = hn::Add(hn::And(pe, low16), hn::And(po, low16));
          const auto hi = hn::Add(hn::ShiftRight<16>(pe), hn::ShiftRight<16>(po));
          return hn::Add(acc, hn::Add(lo, hi));
        };
        a0 = step(q0, a0);
        a1 = step(q0 + 1, a1);
        a2 = step(q0 + 2, a2);
        a3 = step(q0 + 3, a3);
      }
      hn::StoreU(a0, d32, reinterpret_cast<std::uint32_t*>(dots + (q0 + 0) * kTileRows + r0));
      hn::StoreU(a1, d32, reinterpret_cast<std::uint32_t*>(dots + (q0 + 1) * kTileRows + r0));
      hn::StoreU(a2, d32, reinterpret_cast<std::uint32_t*>(dots + (q0 + 2) * kTileRows + r0));
      hn::StoreU(a3, d32, reinterpret_cast<std::uint32_t*>(dots + (q0 + 3) * kTileRows + r0));
    }
  }
#endif
}

void Top2Hwy(const std::int32_t* dots, const std::int32_t* query_norms, const std::int32_t* row_norms,
             std::int32_t first_row, std::int32_t* best_d, std::int32_t* best_i, std::int32_t* second_d) {
  const hn::CappedTag<std::int32_t, kBlockRows> d;
  const std::size_t n = hn::Lanes(d);
  if (kBlockRows % n != 0) {  // odd SVE lengths: plain code, same semantics
    for (std::size_t q = 0; q < kTileQueries; ++q)
      for (std::size_t r = 0; r < kTileRows; ++r) {
        const std::size_t l = q * kBlockRows + r % kBlockRows;
        const std::int32_t dist = query_norms[q] + row_norms[r] - 2 * dots[q * kTileRows + r];
        second_d[l] = std::min(second_d[l], std::max(best_d[l], dist));
        if (dist < best_d[l]) {
          best_d[l] = dist;
          best_i[l] = first_row + static_cast<std::int32_t>(r);
        }
      }
    return;
  }
  const auto iota = hn::Iota(d, 0);
  for (std::size_t q = 0; q < kTileQueries; ++q) {
    const auto qn = hn::Set(d, query_norms[q]);
    for (std::size_t c = 0; c < kBlockRows; c += n) {
      std::int32_t* bd = best_d + q * kBlockRows + c;
      std::int32_t* bi = best_i + q * kBlockRows + c;
      std::int32_t* sd = second_d + q * kBlockRows + c;
      auto best = hn::LoadU(d, bd);
      auto idx = hn::LoadU(d, bi);
      auto second = hn::LoadU(d, sd);
      for (std::size_t h = 0; h < kTileRows; h += kBlockRows) {
        const std::size_t off = h + c;
        const auto dist =
            hn::Sub(hn::Add(qn, hn::LoadU(d, row_norms + off)), hn::ShiftLeft<1>(hn::LoadU(d, dots + q * kTileRows + off)));
        const auto rows = hn::Add(iota, hn::Set(d, first_row + static_cast<std::int32_t>(off)));
        const auto better = hn::Lt(dist, best);
        second = hn::Min(second, hn::Max(best, dist));
        idx = hn::IfThenElse(better, rows, idx);
        best = hn::Min(best, dist);
      }
      hn::StoreU(best, d, bd);
      hn::StoreU(idx, d, bi);
      hn::StoreU(second, d, sd);
    }
  }
}

std::uint32_t L2SqrHwy(const std::uint8_t* a, const std::uint8_t* b) {
#if HWY_TARGET == HWY_SCALAR
  return l2sqr_u8_scalar(a, b);
#else
  const hn::CappedTag<std::uint8_t, 64> d8;
  const hn::Repartition<std::int16_t, decltype(d8)> d16;
  const hn::Repartition<std::int32_t, decltype(d8)> d32;
  const hn::Half<decltype(d8)> dh;
  const std::size_t n = hn::Lanes(d8);
  auto sum0 = hn::Zero(d32);
  auto sum1 = hn::Zero(d32);
  std::size_t k = 0;
  for (; k + n <= kDims; k += n) {
    const auto va = hn::LoadU(d8, a + k);
    const auto vb = hn::LoadU(d8, b + k);
    const auto diff = hn::Or(hn::SaturatedSub(va, vb), hn::SaturatedSub(vb, va));
    const auto lo = hn::BitCast(d16, hn::PromoteTo(hn::Rebind<std::uint16_t, decltype(dh)>(), hn::LowerHalf(dh, diff)));
    const auto hi = hn::BitCast(d16, hn::PromoteTo(hn::Rebind<std::uint16_t, decltype(dh)>(), hn::UpperHalf(dh, diff)));
    sum0 = hn::ReorderWidenMulAccumulate(d32, lo, lo, sum0, sum1);
    sum0 = hn::ReorderWidenMulAccumulate(d32, hi, hi, sum0, sum1);
  }
  auto total = static_cast<std::uint32_t>(hn::GetLane(hn::SumOfLanes(d32, hn::Add(sum0, sum1))));
  for (; k < kDims; ++k) {
    const int diff = int{a[k]} - int{b[k]};
    total += static_cast<std::uint32_t>(diff * diff);
  }
  return total;
#endif
}

}  // namespace HWY_NAMESPACE
}  // namespace rangesift::search::kernel
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace rangesift::search::kernel {

HWY_EXPORT(DotTileHwy);
HWY_EXPORT(Top2Hwy);
HWY_EXPORT(L2SqrHwy);

void dot_tile_highway(const TileInput& in, std::int32_t* dots) { HWY_DYNAMIC_DISPATCH(DotTileHwy)(in, dots); }

namespace {
void top2_dispatch(const std::int32_t* dots, const std::int32_t* qn, const std::int32_t* rn, std::int32_t first_row,
                   std::int32_t* bd, std::int32_t* bi, std::int32_t* sd) {
  HWY_DYNAMIC_DISPATCH(Top2Hwy)(dots, qn, rn, first_row, bd, bi, sd);
}
std::uint32_t l2_dispatch(const std::uint8_t* a, const std::uint8_t* b) { return HWY_DYNAMIC_DISPATCH(L2SqrHwy)(a, b); }
}  // namespace

Top2Fn top2_update() { return &top2_dispatch; }
L2Fn l2sqr_u8() { return &l2_dispatch; }

}  // namespace rangesift::search::kernel
#endif
