// Kernel selection (runtime CPU detection), the scalar reference and the packing shared by all kernels.
#include "search/kernels.hpp"

#include <cstdlib>
#include <cstring>

#include "base/log.hpp"

#if defined(__aarch64__)
#include <asm/hwcap.h>
#include <sys/auxv.h>
#endif

namespace rangesift::search::kernel {

std::string_view to_string(Isa isa) noexcept {
  switch (isa) {
    case Isa::scalar: return "scalar";
    case Isa::highway: return "highway";
    case Isa::avx512_vnni: return "avx512_vnni";
    case Isa::neon_dotprod: return "neon_dotprod";
  }
  return "?";
}

namespace {

bool cpu_has(Isa isa) noexcept {
  switch (isa) {
    case Isa::scalar:
    case Isa::highway: return true;
    case Isa::avx512_vnni:
#if defined(__x86_64__)
      __builtin_cpu_init();
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512vnni");
#else
      return false;
#endif
    case Isa::neon_dotprod:
#if defined(__aarch64__)
      return (::getauxval(AT_HWCAP) & HWCAP_ASIMDDP) != 0;
#else
      return false;
#endif
  }
  return false;
}

}  // namespace

DotKernel kernel_for(Isa isa) {
  if (!cpu_has(isa)) return {isa, nullptr, 0};
  switch (isa) {
    case Isa::scalar: return {isa, &dot_tile_scalar, 1};
    case Isa::highway: return {isa, &dot_tile_highway, 0};
#if defined(__x86_64__)
    case Isa::avx512_vnni: return {isa, &dot_tile_avx512_vnni, 64};
#endif
#if defined(__aarch64__)
    case Isa::neon_dotprod: return {isa, &dot_tile_neon_dotprod, 16};
#endif
    default: return {isa, nullptr, 0};
  }
}

std::vector<Isa> available_isas() {
  std::vector<Isa> out;
  for (Isa isa : {Isa::scalar, Isa::highway, Isa::avx512_vnni, Isa::neon_dotprod})
    if (kernel_for(isa).fn != nullptr) out.push_back(isa);
  return out;
}

DotKernel best_kernel() {
  if (const char* env = std::getenv("RANGESIFT_SEARCH_KERNEL"); env != nullptr && *env != '\0') {
    for (Isa isa : {Isa::scalar, Isa::highway, Isa::avx512_vnni, Isa::neon_dotprod})
      if (to_string(isa) == env) {
        if (auto k = kernel_for(isa); k.fn != nullptr) return k;
        RS_LOG(warning, "search", "RANGESIFT_SEARCH_KERNEL=%s: this CPU lacks it, choosing automatically", env);
      }
  }
  for (Isa isa : {Isa::avx512_vnni, Isa::neon_dotprod})
    if (auto k = kernel_for(isa); k.fn != nullptr) return k;
  return kernel_for(Isa::highway);
}

std::size_t packed_bytes(std::size_t n) noexcept { return (n + kTileRows - 1) / kTileRows * kTileRows * kDims; }

void pack_rows(const std::uint8_t* rows, std::size_t n, std::uint8_t* packed) noexcept {
  const std::size_t padded = (n + kTileRows - 1) / kTileRows * kTileRows;
  for (std::size_t b = 0; b < padded / kBlockRows; ++b) {
    std::uint8_t* out = packed + b * kBlockBytes;
    for (std::size_t k4 = 0; k4 < kDims / 4; ++k4)
      for (std::size_t r = 0; r < kBlockRows; ++r, out += 4) {
        const std::size_t row = b * kBlockRows + r;
        if (row < n)
          std::memcpy(out, rows + row * kDims + k4 * 4, 4);
        else
          std::memset(out, 0, 4);
      }
  }
}

void dot_tile_scalar(const TileInput& in, std::int32_t* dots) {
  for (std::size_t q = 0; q < kTileQueries; ++q)
    for (std::size_t r = 0; r < kTileRows; ++r) {
      const std::uint8_t* block = in.packed + (r / kBlockRows) * kBlockBytes;
      std::int32_t sum = 0;
      for (std::size_t k = 0; k < kDims; ++k)
        sum += std::int32_t{in.queries[q * kDims + k]} * block[(k / 4) * kBlockRows * 4 + (r % kBlockRows) * 4 + k % 4];
      dots[q * kTileRows + r] = sum;
    }
}

std::uint32_t l2sqr_u8_scalar(const std::uint8_t* a, const std::uint8_t* b) noexcept {
  std::uint32_t s = 0;
  for (std::size_t k = 0; k < kDims; ++k) {
    const int d = int{a[k]} - int{b[k]};
    s += static_cast<std::uint32_t>(d * d);
  }
  return s;
}

}  // namespace rangesift::search::kernel
