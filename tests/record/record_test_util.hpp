#pragma once
// Builds small synthetic recordings for the record tests: a colour stream and a range stream, interleaved.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "record/format.hpp"
#include "record/writer.hpp"

namespace rangesift::record::testing {

inline std::vector<char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

inline void write_bytes(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline RecordingHeader two_stream_header(int w = 32, int h = 24) {
  RecordingHeader hdr;
  StreamInfo colour;
  colour.id = 0;
  colour.role = StreamRole::colour;
  colour.format = PixelFormat::bgr8;
  colour.width = w;
  colour.height = h;
  colour.name = "colour";
  colour.intrinsics = {525, 525, w / 2.0, h / 2.0};
  colour.calibration = "fx=525\n";
  StreamInfo range = colour;
  range.id = 1;
  range.role = StreamRole::range;
  range.format = PixelFormat::range_u16;
  range.name = "tof";
  range.range_unit_mm = 1.0f;
  range.range_invalid_high = 0;
  hdr.streams = {colour, range};
  hdr.config_text = "[pipeline]\nbins = 9\n";
  hdr.source = "record tests";
  hdr.created_unix_ns = 1'700'000'000'000'000'000;
  return hdr;
}

// Deterministic image content for record `i` of `stream`.
inline std::vector<std::byte> test_image(const StreamInfo& s, std::uint64_t i) {
  std::vector<std::byte> img(static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height) *
                             static_cast<std::size_t>(pixel_bytes(s.format)));
  for (std::size_t k = 0; k < img.size(); ++k) img[k] = static_cast<std::byte>((k * 7 + i * 13 + s.id) & 0xffu);
  return img;
}

inline FrameRecord test_record(const StreamInfo& s, std::uint64_t pair, Nanos period_ns) {
  FrameRecord r;
  r.stream_id = s.id;
  r.format = s.format;
  r.width = s.width;
  r.height = s.height;
  r.frame_id = pair;
  r.t_capture_ns = 1'000'000'000 + static_cast<Nanos>(pair) * period_ns + s.id * 1000;
  r.t_dequeue_ns = r.t_capture_ns + 500;
  r.range_unit_mm = s.range_unit_mm;
  r.range_invalid_high = s.range_invalid_high;
  return r;
}

// `pairs` colour+range pairs: records 2p (colour) and 2p+1 (range).
inline void write_recording(const std::string& path, std::uint64_t pairs, const WriterOptions& options = {},
                            Nanos period_ns = 20'000'000, bool close = true) {
  const auto hdr = two_stream_header();
  auto w = Writer::create(path, hdr, options);
  if (!w) throw std::runtime_error(w.error().message());
  for (std::uint64_t p = 0; p < pairs; ++p) {
    for (const auto& s : hdr.streams) {
      auto img = test_image(s, p);
      if (auto st = (*w)->append(test_record(s, p, period_ns), img); !st)
        throw std::runtime_error(st.error().message());
    }
  }
  if (close) {
    if (auto st = (*w)->close(); !st) throw std::runtime_error(st.error().message());
    return;
  }
  // A writer that never got to close(): what is on disk after flush() is all there is.
  if (auto st = (*w)->flush(); !st) throw std::runtime_error(st.error().message());
  const auto snapshot = path + ".snapshot";
  std::filesystem::copy_file(path, snapshot, std::filesystem::copy_options::overwrite_existing);
  w->reset();
  std::filesystem::rename(snapshot, path);
}

inline std::string temp_path(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("rangesift_record_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

}  // namespace rangesift::record::testing
