// ARMv8.2 dot-product (UDOT) tile, u8 x u8 -> u32 directly. Called only when HWCAP_ASIMDDP says the CPU has it:
// the Pi 4's Cortex-A72 does not, and executing UDOT there is SIGILL.
#include "search/kernels.hpp"

#if defined(__aarch64__)
#include <arm_neon.h>

namespace rangesift::search::kernel {

__attribute__((target("arch=armv8.2-a+dotprod"))) void dot_tile_neon_dotprod(const TileInput& in,
                                                                             std::int32_t* dots) {
  // 4 queries x 16 rows per pass (16 accumulators + 4 query + 4 row registers of the 32).
  for (std::size_t qh = 0; qh < kTileQueries; qh += 4)
    for (std::size_t blk = 0; blk < 2; ++blk) {
      const std::uint8_t* block = in.packed + blk * kBlockBytes;
      uint32x4_t acc[4][4];
      for (auto& a : acc)
        for (auto& v : a) v = vdupq_n_u32(0);
      for (std::size_t k16 = 0; k16 < kDims / 16; ++k16) {
        uint8x16_t qv[4];
        for (std::size_t q = 0; q < 4; ++q) qv[q] = vld1q_u8(in.queries + (qh + q) * kDims + k16 * 16);
#define RS_UDOT_STEP(J)                                                          \
  {                                                                              \
    const std::uint8_t* rows = block + (k16 * 4 + (J)) * kBlockRows * 4;          \
    const uint8x16_t r0 = vld1q_u8(rows), r1 = vld1q_u8(rows + 16);               \
    const uint8x16_t r2 = vld1q_u8(rows + 32), r3 = vld1q_u8(rows + 48);          \
    for (std::size_t q = 0; q < 4; ++q) {                                        \
      acc[q][0] = vdotq_laneq_u32(acc[q][0], r0, qv[q], J);                      \
      acc[q][1] = vdotq_laneq_u32(acc[q][1], r1, qv[q], J);                      \
      acc[q][2] = vdotq_laneq_u32(acc[q][2], r2, qv[q], J);                      \
      acc[q][3] = vdotq_laneq_u32(acc[q][3], r3, qv[q], J);                      \
    }                                                                            \
  }
        RS_UDOT_STEP(0)
        RS_UDOT_STEP(1)
        RS_UDOT_STEP(2)
        RS_UDOT_STEP(3)
#undef RS_UDOT_STEP
      }
      for (std::size_t q = 0; q < 4; ++q)
        for (std::size_t v = 0; v < 4; ++v)
          vst1q_s32(dots + (qh + q) * kTileRows + blk * kBlockRows + v * 4, vreinterpretq_s32_u32(acc[q][v]));
    }
}

}  // namespace rangesift::search::kernel
#endif
