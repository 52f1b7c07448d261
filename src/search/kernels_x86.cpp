// AVX-512 VNNI dot-product tile. VPDPBUSD multiplies unsigned by *signed* bytes, so the query is passed as
// q' = q - 128 (XOR 0x80) and the result corrected: q.d = q'.d + 128 * sum(d).
#include "search/kernels.hpp"

#if defined(__x86_64__)
// GCC 12 warns about the _mm512_undefined_* placeholders inside its own AVX-512 headers (false positive).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>

#include <cstring>

namespace rangesift::search::kernel {

// GCC 12 surrounds _mm512_dpbusd_epi32 on an accumulator array with register-to-register copies (two per
// instruction, measured: the scan ran at ~50 % of peak); the same instruction as inline asm on a tied operand is
// scheduled cleanly.
#define RS_DPBUSD(acc, bytes, words) __asm__("vpdpbusd %2, %1, %0" : "+v"(acc) : "v"(bytes), "v"(words))

// The 8 queries x 32 rows tile both kernels share, spelled once. Macros, not functions or arrays: the 16
// accumulators must stay named register variables in the caller (see above), which an inlined helper taking
// them by reference does not guarantee.
#define RS_VNNI_ZERO_ACCUMULATORS                                                                   \
  __m512i a00 = _mm512_setzero_si512(), a01 = _mm512_setzero_si512(), a10 = _mm512_setzero_si512(), \
          a11 = _mm512_setzero_si512(), a20 = _mm512_setzero_si512(), a21 = _mm512_setzero_si512(), \
          a30 = _mm512_setzero_si512(), a31 = _mm512_setzero_si512(), a40 = _mm512_setzero_si512(), \
          a41 = _mm512_setzero_si512(), a50 = _mm512_setzero_si512(), a51 = _mm512_setzero_si512(), \
          a60 = _mm512_setzero_si512(), a61 = _mm512_setzero_si512(), a70 = _mm512_setzero_si512(), \
          a71 = _mm512_setzero_si512()
#define RS_VNNI_QUERY(q, qs, k4, d0, d1)                                        \
  do {                                                                          \
    const __m512i qw = _mm512_set1_epi32(load_word((qs) + (q)*kDims + (k4)*4)); \
    RS_DPBUSD(a##q##0, d0, qw);                                                 \
    RS_DPBUSD(a##q##1, d1, qw);                                                 \
  } while (0)
#define RS_VNNI_TILE(b0, b1, qs)                          \
  for (std::size_t k4 = 0; k4 < kDims / 4; ++k4) {        \
    const __m512i d0 = _mm512_load_si512((b0) + k4 * 64); \
    const __m512i d1 = _mm512_load_si512((b1) + k4 * 64); \
    RS_VNNI_QUERY(0, qs, k4, d0, d1);                     \
    RS_VNNI_QUERY(1, qs, k4, d0, d1);                     \
    RS_VNNI_QUERY(2, qs, k4, d0, d1);                     \
    RS_VNNI_QUERY(3, qs, k4, d0, d1);                     \
    RS_VNNI_QUERY(4, qs, k4, d0, d1);                     \
    RS_VNNI_QUERY(5, qs, k4, d0, d1);                     \
    RS_VNNI_QUERY(6, qs, k4, d0, d1);                     \
    RS_VNNI_QUERY(7, qs, k4, d0, d1);                     \
  }

namespace {
inline std::int32_t load_word(const std::uint8_t* p) noexcept {
  std::int32_t w;
  std::memcpy(&w, p, 4);
  return w;
}
}  // namespace

// 8 queries x 32 rows: 16 accumulators as named variables (an array of them is kept in memory once asm touches it).
__attribute__((target("avx512f,avx512bw,avx512vnni"))) void dot_tile_avx512_vnni(const TileInput& in,
                                                                                 std::int32_t* dots) {
  RS_VNNI_ZERO_ACCUMULATORS;
  const std::uint8_t* b0 = in.packed;
  const std::uint8_t* b1 = in.packed + kBlockBytes;
  const std::uint8_t* qs = in.queries_signed;
  RS_VNNI_TILE(b0, b1, qs);
  const __m512i s0 = _mm512_loadu_si512(in.row_bias);
  const __m512i s1 = _mm512_loadu_si512(in.row_bias + kBlockRows);
  _mm512_storeu_si512(dots + 0 * kTileRows, _mm512_add_epi32(a00, s0));
  _mm512_storeu_si512(dots + 0 * kTileRows + kBlockRows, _mm512_add_epi32(a01, s1));
  _mm512_storeu_si512(dots + 1 * kTileRows, _mm512_add_epi32(a10, s0));
  _mm512_storeu_si512(dots + 1 * kTileRows + kBlockRows, _mm512_add_epi32(a11, s1));
  _mm512_storeu_si512(dots + 2 * kTileRows, _mm512_add_epi32(a20, s0));
  _mm512_storeu_si512(dots + 2 * kTileRows + kBlockRows, _mm512_add_epi32(a21, s1));
  _mm512_storeu_si512(dots + 3 * kTileRows, _mm512_add_epi32(a30, s0));
  _mm512_storeu_si512(dots + 3 * kTileRows + kBlockRows, _mm512_add_epi32(a31, s1));
  _mm512_storeu_si512(dots + 4 * kTileRows, _mm512_add_epi32(a40, s0));
  _mm512_storeu_si512(dots + 4 * kTileRows + kBlockRows, _mm512_add_epi32(a41, s1));
  _mm512_storeu_si512(dots + 5 * kTileRows, _mm512_add_epi32(a50, s0));
  _mm512_storeu_si512(dots + 5 * kTileRows + kBlockRows, _mm512_add_epi32(a51, s1));
  _mm512_storeu_si512(dots + 6 * kTileRows, _mm512_add_epi32(a60, s0));
  _mm512_storeu_si512(dots + 6 * kTileRows + kBlockRows, _mm512_add_epi32(a61, s1));
  _mm512_storeu_si512(dots + 7 * kTileRows, _mm512_add_epi32(a70, s0));
  _mm512_storeu_si512(dots + 7 * kTileRows + kBlockRows, _mm512_add_epi32(a71, s1));
}

// Fused scan: the tile above plus the top-2 update while the dot products are still in registers.
// dist = |q|^2 + (|d|^2 - 2 * 128 * sum(d)) - 2 * (q' . d), with q' = q - 128.
__attribute__((target("avx512f,avx512bw,avx512vnni"))) void scan_avx512_vnni(const ScanInput& in, std::int32_t* best_d,
                                                                             std::int32_t* best_i,
                                                                             std::int32_t* second_d) {
  const std::uint8_t* qs = in.queries_signed;
  const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  for (std::int32_t r = in.first_row; r < in.end_row; r += static_cast<std::int32_t>(kTileRows)) {
    const std::size_t off = static_cast<std::size_t>(r - in.first_row);
    const std::uint8_t* b0 = in.packed + off * kDims;
    const std::uint8_t* b1 = b0 + kBlockBytes;
    RS_VNNI_ZERO_ACCUMULATORS;
    RS_VNNI_TILE(b0, b1, qs);
    const __m512i two = _mm512_set1_epi32(2);
    const __m512i rn0 = _mm512_sub_epi32(_mm512_loadu_si512(in.row_norms + off),
                                         _mm512_mullo_epi32(two, _mm512_loadu_si512(in.row_bias + off)));
    const __m512i rn1 = _mm512_sub_epi32(_mm512_loadu_si512(in.row_norms + off + kBlockRows),
                                         _mm512_mullo_epi32(two, _mm512_loadu_si512(in.row_bias + off + kBlockRows)));
    const __m512i idx0 = _mm512_add_epi32(iota, _mm512_set1_epi32(r));
    const __m512i idx1 = _mm512_add_epi32(iota, _mm512_set1_epi32(r + static_cast<std::int32_t>(kBlockRows)));
    auto update = [&](std::size_t q, __m512i acc0, __m512i acc1) __attribute__((target("avx512f,avx512bw"))) {
      const __m512i qn = _mm512_set1_epi32(in.query_norms[q]);
      std::int32_t* bd = best_d + q * kBlockRows;
      std::int32_t* bi = best_i + q * kBlockRows;
      std::int32_t* sd = second_d + q * kBlockRows;
      __m512i best = _mm512_loadu_si512(bd), index = _mm512_loadu_si512(bi), second = _mm512_loadu_si512(sd);
      const __m512i dist0 = _mm512_sub_epi32(_mm512_add_epi32(qn, rn0), _mm512_add_epi32(acc0, acc0));
      __mmask16 lt = _mm512_cmplt_epi32_mask(dist0, best);
      second = _mm512_min_epi32(second, _mm512_max_epi32(best, dist0));
      index = _mm512_mask_mov_epi32(index, lt, idx0);
      best = _mm512_min_epi32(best, dist0);
      const __m512i dist1 = _mm512_sub_epi32(_mm512_add_epi32(qn, rn1), _mm512_add_epi32(acc1, acc1));
      lt = _mm512_cmplt_epi32_mask(dist1, best);
      second = _mm512_min_epi32(second, _mm512_max_epi32(best, dist1));
      index = _mm512_mask_mov_epi32(index, lt, idx1);
      best = _mm512_min_epi32(best, dist1);
      _mm512_storeu_si512(bd, best);
      _mm512_storeu_si512(bi, index);
      _mm512_storeu_si512(sd, second);
    };
    update(0, a00, a01);
    update(1, a10, a11);
    update(2, a20, a21);
    update(3, a30, a31);
    update(4, a40, a41);
    update(5, a50, a51);
    update(6, a60, a61);
    update(7, a70, a71);
  }
}

}  // namespace rangesift::search::kernel
#pragma GCC diagnostic pop
#endif
