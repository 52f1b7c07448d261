// Writes the seed corpus for the recording-reader fuzzer (run once; the output is committed):
//   make_record_seeds DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "../record/record_test_util.hpp"
#include "record/codec.hpp"
#include "record/writer.hpp"

int main(int argc, char** argv) {
  using namespace rangesift::record;
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_record_seeds DIR\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  const auto p = [&](const char* name) { return (dir / name).string(); };
  testing::write_recording(p("complete_2pairs"), 2);
  WriterOptions z;
  z.codec = Codec::zstd;
  if (zstd_available()) testing::write_recording(p("complete_zstd"), 2, z);
  testing::write_recording(p("unclosed_1pair"), 1, {}, 20'000'000, false);
  auto bytes = testing::read_bytes(p("complete_2pairs"));
  testing::write_bytes(p("cut_mid_record"), std::vector<char>(bytes.begin(), bytes.begin() + 2000));
  auto flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x01;
  testing::write_bytes(p("flipped_byte"), flipped);
  testing::write_bytes(p("header_only"), std::vector<char>(bytes.begin(), bytes.begin() + 300));
  std::printf("seeds written to %s\n", dir.c_str());
  return 0;
}
