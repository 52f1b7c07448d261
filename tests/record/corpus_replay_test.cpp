// Replays the committed fuzz seed corpus (and every crash the fuzzer ever found, once committed there) through
// the parser in normal builds, so inputs that once broke it stay covered without libFuzzer.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "record/parser.hpp"

namespace rangesift::record {
namespace {

TEST(FuzzCorpus, EverySeedParsesWithoutCrashing) {
  const std::filesystem::path dir = RANGESIFT_FUZZ_CORPUS;
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  int files = 0;
  int good = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    std::vector<char> raw{std::istreambuf_iterator<char>(in), {}};
    Parser p(std::as_bytes(std::span(raw.data(), raw.size())));
    ++files;
    if (p.begin() != ParseStatus::ok) continue;
    FrameView f;
    ParseStatus s;
    std::uint64_t n = 0;
    while ((s = p.next(f)) == ParseStatus::ok) {
      ASSERT_EQ(f.image.size(), f.meta.image_bytes());
      ++n;
    }
    EXPECT_EQ(n, p.records());
    EXPECT_FALSE(p.message().empty());
    if (s == ParseStatus::end) ++good;
  }
  EXPECT_GE(files, 3);
  EXPECT_GE(good, 1) << "the corpus should hold at least one intact recording";
}

}  // namespace
}  // namespace rangesift::record
