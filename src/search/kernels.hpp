#pragma once
// The exact-search compute kernels behind one portable interface, picked at run time by what the CPU has:
//   avx512_vnni   x86 VPDPBUSD (u8 x s8 -> i32, 64 MAC per instruction)
//   neon_dotprod  ARMv8.2 UDOT (u8 x u8 -> u32); Cortex-A76 class (Pi 5, RK3588), *not* the Pi 4's A72
//   highway       Google Highway, any target it dispatches to (SSE4/AVX2/AVX-512/NEON/SVE): the portable fallback
//   scalar        the reference the tests compare every other kernel against
// Highway 1.0.3 has no 8-bit dot product op, hence the two hand-intrinsic kernels; they are compiled with per-function
// target attributes (never file-wide flags) so no other code in the binary can pick up instructions the CPU lacks.
//
// Database rows are packed for these kernels in blocks of 16 rows: for each group of 4 dimensions k4 (0..31), the
// 4 bytes of row 0, row 1, ... row 15 -> 2048 bytes per block. One 32-bit lane then holds 4 bytes of one row, so a
// SIMD multiply-accumulate against a broadcast query word yields 16 (or 4) rows' partial dot products at once and no
// horizontal reduction is needed.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

namespace rangesift::search::kernel {

inline constexpr std::size_t kDims = 128;
inline constexpr std::size_t kBlockRows = 16;
inline constexpr std::size_t kBlockBytes = kBlockRows * kDims;
inline constexpr std::size_t kTileRows = 32;    // two blocks
inline constexpr std::size_t kTileQueries = 8;  // queries per tile

struct TileInput {
  const std::uint8_t* queries;         // kTileQueries x 128, row-major
  const std::uint8_t* queries_signed;  // the same XOR 0x80 (int8), for kernels with a signed operand
  const std::uint8_t* packed;          // kTileRows rows = 2 packed blocks
  const std::int32_t* row_bias;        // kTileRows values 128 * (sum of the row's bytes), for signed kernels
};

// dots[q * kTileRows + r] = queries[q] . row[r] (exact int32).
using DotTileFn = void (*)(const TileInput& in, std::int32_t* dots);

enum class Isa { scalar, highway, avx512_vnni, neon_dotprod };
std::string_view to_string(Isa isa) noexcept;

struct DotKernel {
  Isa isa = Isa::scalar;
  DotTileFn fn = nullptr;
  std::uint32_t macs_per_instruction = 0;  // for the peak measurement in the benchmark
};

// The fastest kernel this CPU runs. RANGESIFT_SEARCH_KERNEL=scalar|highway|avx512_vnni|neon_dotprod overrides
// (ignored with a warning if the CPU lacks it).
DotKernel best_kernel();
// The kernel for `isa`, or fn == nullptr if this CPU (or this build's architecture) lacks it.
DotKernel kernel_for(Isa isa);
std::vector<Isa> available_isas();

// Packs `n` row-major rows into ceil(n / kTileRows) * 2 blocks; padding rows are zero.
void pack_rows(const std::uint8_t* rows, std::size_t n, std::uint8_t* packed) noexcept;
std::size_t packed_bytes(std::size_t n) noexcept;

// Per-query running top-2 state, 16 lanes per query: lane l holds the best and second distance of rows == l mod 16.
struct Top2State {
  std::int32_t* best_d;    // nq x 16
  std::int32_t* best_i;    // nq x 16
  std::int32_t* second_d;  // nq x 16
};
// Folds one tile's dots into the state of its kTileQueries queries: dist = |q|^2 + |d|^2 - 2 q.d.
using Top2Fn = void (*)(const std::int32_t* dots, const std::int32_t* query_norms, const std::int32_t* row_norms,
                        std::int32_t first_row, std::int32_t* best_d, std::int32_t* best_i, std::int32_t* second_d);
Top2Fn top2_update();  // Highway, dispatched

// Squared L2 distance of two 128-byte descriptors (for the approximate index), Highway-dispatched.
using L2Fn = std::uint32_t (*)(const std::uint8_t* a, const std::uint8_t* b);
L2Fn l2sqr_u8();
std::uint32_t l2sqr_u8_scalar(const std::uint8_t* a, const std::uint8_t* b) noexcept;

// Implementations (kernels_*.cpp).
void dot_tile_scalar(const TileInput& in, std::int32_t* dots);
void dot_tile_highway(const TileInput& in, std::int32_t* dots);
#if defined(__x86_64__)
void dot_tile_avx512_vnni(const TileInput& in, std::int32_t* dots);
#endif
#if defined(__aarch64__)
void dot_tile_neon_dotprod(const TileInput& in, std::int32_t* dots);
#endif

}  // namespace rangesift::search::kernel
