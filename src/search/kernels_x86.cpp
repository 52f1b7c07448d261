// AVX-512 VNNI dot-product tile. VPDPBUSD multiplies unsigned by *signed* bytes, so the query is passed as
// q' = q - 128 (XOR 0x80) and the result corrected: q.d = q'.d + 128 * sum(d).
#include "search/kernels.hpp"

#if defined(__x86_64__)
#include <immintrin.h>

#include <cstring>

namespace rangesift::search::kernel {

__attribute__((target("avx512f,avx512bw,avx512vnni"))) void dot_tile_avx512_vnni(const TileInput& in,
                                                                                 std::int32_t* dots) {
  __m512i acc[kTileQueries][2];
  for (auto& a : acc) a[0] = a[1] = _mm512_setzero_si512();
  const std::uint8_t* b0 = in.packed;
  const std::uint8_t* b1 = in.packed + kBlockBytes;
  for (std::size_t k4 = 0; k4 < kDims / 4; ++k4) {
    const __m512i d0 = _mm512_load_si512(b0 + k4 * 64);
    const __m512i d1 = _mm512_load_si512(b1 + k4 * 64);
    for (std::size_t q = 0; q < kTileQueries; ++q) {
      std::int32_t word;
      std::memcpy(&word, in.queries_signed + q * kDims + k4 * 4, 4);
      const __m512i qw = _mm512_set1_epi32(word);
      acc[q][0] = _mm512_dpbusd_epi32(acc[q][0], d0, qw);
      acc[q][1] = _mm512_dpbusd_epi32(acc[q][1], d1, qw);
    }
  }
  const __m512i s0 = _mm512_loadu_si512(in.row_bias);
  const __m512i s1 = _mm512_loadu_si512(in.row_bias + kBlockRows);
  for (std::size_t q = 0; q < kTileQueries; ++q) {
    _mm512_storeu_si512(dots + q * kTileRows, _mm512_add_epi32(acc[q][0], s0));
    _mm512_storeu_si512(dots + q * kTileRows + kBlockRows, _mm512_add_epi32(acc[q][1], s1));
  }
}

}  // namespace rangesift::search::kernel
#endif
