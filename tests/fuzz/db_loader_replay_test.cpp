// Runs the fuzz seed corpus through the loader in the ordinary (gcc, gtest) build: valid seeds load, broken seeds are
// refused, nothing crashes. Seeds named valid_* must be accepted, all others refused.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "db_loader_target.hpp"

namespace {

TEST(FuzzCorpusReplay, EverySeedIsHandled) {
  const std::filesystem::path dir = std::filesystem::path(RANGESIFT_SOURCE_DIR) / "tests/fuzz/corpus/db_loader";
  std::size_t seeds = 0, valid = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file() || entry.path().extension() == ".md") continue;
    std::ifstream in(entry.path(), std::ios::binary);
    const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
    const bool accepted = rangesift::fuzz::load_database(bytes.data(), bytes.size());
    const bool want = entry.path().filename().string().starts_with("valid_");
    EXPECT_EQ(accepted, want) << entry.path();
    ++seeds;
    valid += want;
  }
  EXPECT_GE(seeds, 6u);
  EXPECT_GE(valid, 2u);
}

// Until a Clang with std::expected runs the libFuzzer target here, a bounded, seeded mutation loop in the normal
// build (and under the asan preset): byte flips, random 32/64-bit values at header and record offsets, truncation
// and extension of every seed.
TEST(FuzzCorpusReplay, SeededMutationsNeverCrash) {
  const std::filesystem::path dir = std::filesystem::path(RANGESIFT_SOURCE_DIR) / "tests/fuzz/corpus/db_loader";
  std::vector<std::vector<std::uint8_t>> seeds;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().filename().string().starts_with("valid_")) {
      std::ifstream in(entry.path(), std::ios::binary);
      seeds.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
  ASSERT_FALSE(seeds.empty());
  std::mt19937_64 rng(20261213);
  std::size_t accepted = 0;
  for (int it = 0; it < 20000; ++it) {
    auto bytes = seeds[rng() % seeds.size()];
    const int edits = 1 + int(rng() % 4);
    for (int e = 0; e < edits && !bytes.empty(); ++e) {
      switch (rng() % 5) {
        case 0:
          bytes[rng() % bytes.size()] ^= std::uint8_t(1u << (rng() % 8));
          break;
        case 1: {  // a random 32-bit value at a 4-aligned offset (counts, offsets, ids)
          const std::size_t at = (rng() % bytes.size()) & ~std::size_t{3};
          const std::uint32_t v = std::uint32_t(rng());
          if (at + 4 <= bytes.size()) std::memcpy(bytes.data() + at, &v, 4);
          break;
        }
        case 2: {  // a small or huge 64-bit value in the header
          const std::size_t at = (rng() % 256) & ~std::size_t{7};
          const std::uint64_t v = (rng() % 2) ? rng() % 4096 : ~std::uint64_t{0} - rng() % 16;
          if (at + 8 <= bytes.size()) std::memcpy(bytes.data() + at, &v, 8);
          break;
        }
        case 3:
          bytes.resize(rng() % (bytes.size() + 1));
          break;
        case 4:
          bytes.resize(bytes.size() + rng() % 300, std::uint8_t(rng()));
          break;
      }
    }
    accepted += rangesift::fuzz::load_database(bytes.data(), bytes.size());
  }
  EXPECT_LT(accepted, 20000u);  // the checksum catches (nearly) every mutation
}

}  // namespace
