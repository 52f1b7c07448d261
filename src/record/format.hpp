#pragma once
// The recording file format, version 1. Little-endian throughout.
//
//   file   := file_header chunk* ; the first chunk is the header chunk, an end chunk closes a clean file
//   file_header (16 B) := magic "RSREC\0\r\n" | u32 version | u32 reserved
//   chunk  := chunk_header (40 B) | payload (stored_size bytes)
//   chunk_header := u32 magic "RSCK" | u32 type | u32 codec | u32 stored_size | u32 raw_size | u32 reserved
//                   | u64 sequence (frame chunks: record index) | u32 payload_crc32c | u32 header_crc32c
//
// One frame record per chunk, each with its own checksums, so a file cut anywhere (power loss) is readable up
// to the last complete record, and damage is reported with the record's index. The "\r\n" in the magic catches
// text-mode mangling. Pure data description: no std::expected here, so the fuzz target builds with clang 14.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "base/frame.hpp"

namespace rangesift::record {

inline constexpr std::array<unsigned char, 8> kFileMagic = {'R', 'S', 'R', 'E', 'C', '\0', '\r', '\n'};
inline constexpr std::uint32_t kFormatVersion = 1;
inline constexpr std::uint32_t kChunkMagic = 0x4b435352u;  // "RSCK" read little-endian
inline constexpr std::size_t kFileHeaderBytes = 16;
inline constexpr std::size_t kChunkHeaderBytes = 40;
inline constexpr std::size_t kFrameMetaBytes = 48;

// Sanity limits: anything above is treated as corruption, never allocated.
inline constexpr std::uint32_t kMaxChunkBytes = 256u << 20;
inline constexpr std::int32_t kMaxDimension = 16384;
inline constexpr std::uint32_t kMaxStreams = 64;
inline constexpr std::uint32_t kMaxTextBytes = 16u << 20;

// Fuzz builds skip checksum verification (the libFuzzer convention) so mutations reach the parsing behind them.
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
inline constexpr bool kCheckChecksums = false;
#else
inline constexpr bool kCheckChecksums = true;
#endif

enum class ChunkType : std::uint32_t { header = 1, frame = 2, end = 3 };
enum class Codec : std::uint32_t { none = 0, zstd = 1 };
enum class StreamRole : std::uint8_t { colour = 0, range = 1, other = 2 };

const char* to_string(StreamRole role) noexcept;
const char* to_string(Codec codec) noexcept;
// Bytes per pixel of a pixel format; 0 for a value that is not a PixelFormat (from a damaged file).
int pixel_bytes(PixelFormat f) noexcept;
const char* pixel_format_name(PixelFormat f) noexcept;  // base's to_string(), "?" for a damaged value
bool valid_pixel_format(std::uint8_t raw) noexcept;

// Pinhole intrinsics of one camera (0 = unknown).
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

struct StreamInfo {
  std::uint16_t id = 0;
  StreamRole role = StreamRole::colour;
  PixelFormat format = PixelFormat::bgr8;
  std::int32_t width = 0;
  std::int32_t height = 0;
  float range_unit_mm = 1.0f;
  std::uint16_t range_invalid_high = 0xffff;
  Intrinsics intrinsics;
  std::string name;         // the camera's config name ("colour", "tof", ...)
  std::string calibration;  // free text (e.g. the camera's calibration file), may be empty
};

struct RecordingHeader {
  std::vector<StreamInfo> streams;
  std::string config_text;  // snapshot of the daemon's config at recording time
  std::string source;       // who wrote this ("rangesift record 0.1.0 from rangesiftd", "rangesift import DIR")
  std::int64_t created_unix_ns = 0;

  [[nodiscard]] const StreamInfo* find(std::uint16_t id) const noexcept {
    for (const auto& s : streams)
      if (s.id == id) return &s;
    return nullptr;
  }
};

// Metadata of one frame record; the image follows it packed (row stride = width * bytes per pixel).
struct FrameRecord {
  std::uint16_t stream_id = 0;
  PixelFormat format = PixelFormat::bgr8;
  FrameStatus status = FrameStatus::ok;
  std::int32_t width = 0;
  std::int32_t height = 0;
  std::uint64_t frame_id = 0;
  Nanos t_capture_ns = 0;
  Nanos t_dequeue_ns = 0;
  float range_unit_mm = 1.0f;
  std::uint16_t range_invalid_high = 0xffff;

  [[nodiscard]] std::size_t image_bytes() const noexcept {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
           static_cast<std::size_t>(pixel_bytes(format));
  }
};

}  // namespace rangesift::record
