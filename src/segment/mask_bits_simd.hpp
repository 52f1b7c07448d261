#pragma once
// One row of a 0/255 mask to one bit per pixel and back (pixel x = bit x % 64 of word x / 64), SIMD (see
// mask_bits_simd.cpp): the binary morphology works on the packed rows, and packing/unpacking is most of its time.
#include <cstddef>
#include <cstdint>

namespace rangesift::segment {

// `words` gets ceil(cols / 64) words; bits past `cols` in the last word are zero.
void pack_mask_row(const std::uint8_t* row, std::size_t cols, std::uint64_t* words);
// Writes `cols` bytes: 255 where the bit is set, else 0.
void unpack_mask_row(const std::uint64_t* words, std::size_t cols, std::uint8_t* row);

}  // namespace rangesift::segment
