// Every kernel this CPU runs computes exactly the scalar reference's dot products and distances.
#include <gtest/gtest.h>

#include <random>

#include "search/aligned_buffer.hpp"
#include "search/kernels.hpp"

namespace rangesift::search::kernel {
namespace {

std::vector<std::uint8_t> random_bytes(std::size_t n, std::uint32_t seed, int max = 255) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, max);
  std::vector<std::uint8_t> v(n);
  for (auto& b : v) b = static_cast<std::uint8_t>(u(rng));
  return v;
}

TEST(Kernels, ScalarAndHighwayAreAlwaysAvailable) {
  const auto isas = available_isas();
  EXPECT_NE(std::find(isas.begin(), isas.end(), Isa::scalar), isas.end());
  EXPECT_NE(std::find(isas.begin(), isas.end(), Isa::highway), isas.end());
  EXPECT_NE(best_kernel().fn, nullptr);
}

TEST(Kernels, EveryAvailableTileMatchesScalar) {
  for (int extreme = 0; extreme < 2; ++extreme) {
    // extreme: all-255 bytes, the overflow corner of every widening trick
    auto rows = extreme ? std::vector<std::uint8_t>(kTileRows * kDims, 255) : random_bytes(kTileRows * kDims, 1);
    auto queries = extreme ? std::vector<std::uint8_t>(kTileQueries * kDims, 255) : random_bytes(kTileQueries * kDims, 2);
    AlignedBuffer<std::uint8_t> packed(packed_bytes(kTileRows));
    pack_rows(rows.data(), kTileRows, packed.data());
    std::vector<std::uint8_t> qs(queries.size());
    for (std::size_t i = 0; i < queries.size(); ++i) qs[i] = queries[i] ^ 0x80;
    std::vector<std::int32_t> bias(kTileRows);
    for (std::size_t r = 0; r < kTileRows; ++r) {
      int s = 0;
      for (std::size_t k = 0; k < kDims; ++k) s += rows[r * kDims + k];
      bias[r] = 128 * s;
    }
    const TileInput in{queries.data(), qs.data(), packed.data(), bias.data()};
    std::vector<std::int32_t> want(kTileQueries * kTileRows);
    for (std::size_t q = 0; q < kTileQueries; ++q)
      for (std::size_t r = 0; r < kTileRows; ++r) {
        int s = 0;
        for (std::size_t k = 0; k < kDims; ++k) s += int{queries[q * kDims + k]} * rows[r * kDims + k];
        want[q * kTileRows + r] = s;
      }
    for (Isa isa : available_isas()) {
      std::vector<std::int32_t> got(want.size(), -7);
      kernel_for(isa).fn(in, got.data());
      EXPECT_EQ(got, want) << to_string(isa) << (extreme ? " (all 255)" : "");
    }
  }
}

TEST(Kernels, PairDistanceMatchesScalar) {
  const auto a = random_bytes(kDims * 50, 3), b = random_bytes(kDims * 50, 4);
  const L2Fn fn = l2sqr_u8();
  for (std::size_t i = 0; i < 50; ++i)
    EXPECT_EQ(fn(a.data() + i * kDims, b.data() + i * kDims), l2sqr_u8_scalar(a.data() + i * kDims, b.data() + i * kDims));
  const std::vector<std::uint8_t> zero(kDims, 0), full(kDims, 255);
  EXPECT_EQ(fn(zero.data(), full.data()), 128u * 255u * 255u);
  EXPECT_EQ(fn(full.data(), full.data()), 0u);
}

}  // namespace
}  // namespace rangesift::search::kernel
