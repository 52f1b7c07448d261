// Mask row <-> bits with Highway (foreach_target, dispatched at run time): a compare and a mask store per vector
// (one instruction pair on AVX-512, a few on NEON) instead of a multiply trick per 8 pixels. The bit layout is the
// bytes of the words in memory order, i.e. pixel x = bit x % 64 of word x / 64 on little-endian machines (x86, arm64).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "segment/mask_bits_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
//
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "hwy/highway.h"
#include "segment/mask_bits_simd.hpp"

HWY_BEFORE_NAMESPACE();
namespace rangesift::segment::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void PackMaskRow(const std::uint8_t* row, std::size_t cols, std::uint64_t* words) {
  const hn::ScalableTag<std::uint8_t> d8;
  const std::size_t n = hn::Lanes(d8);  // a multiple of 8 on every target
  auto* bytes = reinterpret_cast<std::uint8_t*>(words);
  const std::size_t word_count = (cols + 63) / 64;
  std::memset(words, 0, word_count * sizeof(std::uint64_t));
  const auto zero = hn::Zero(d8);
  std::size_t x = 0;
  for (; x + n <= cols; x += n) hn::StoreMaskBits(d8, hn::Ne(hn::LoadU(d8, row + x), zero), bytes + x / 8);
  for (; x < cols; ++x) bytes[x / 8] |= static_cast<std::uint8_t>((row[x] != 0 ? 1U : 0U) << (x % 8));
}

void UnpackMaskRow(const std::uint64_t* words, std::size_t cols, std::uint8_t* row) {
  const hn::ScalableTag<std::uint8_t> d8;
  const std::size_t n = hn::Lanes(d8);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(words);
  std::size_t x = 0;
  for (; x + n <= cols; x += n) hn::StoreU(hn::VecFromMask(d8, hn::LoadMaskBits(d8, bytes + x / 8)), d8, row + x);
  for (; x < cols; ++x) row[x] = ((bytes[x / 8] >> (x % 8)) & 1U) != 0 ? 255 : 0;
}

}  // namespace rangesift::segment::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace rangesift::segment {
HWY_EXPORT(PackMaskRow);
HWY_EXPORT(UnpackMaskRow);

void pack_mask_row(const std::uint8_t* row, std::size_t cols, std::uint64_t* words) {
  HWY_DYNAMIC_DISPATCH(PackMaskRow)(row, cols, words);
}
void unpack_mask_row(const std::uint64_t* words, std::size_t cols, std::uint8_t* row) {
  HWY_DYNAMIC_DISPATCH(UnpackMaskRow)(words, cols, row);
}
}  // namespace rangesift::segment
#endif
