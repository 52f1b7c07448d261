#pragma once
// Layout of the samples on the tap services (same host, so native byte order). Fixed-size, trivially copyable
// headers; image bytes follow the header at the offsets it states. Readers check magic, version, kind and
// every offset against the sample size before use.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace rangesift::tap {

inline constexpr std::uint32_t kWireMagic = 0x50415452u;  // "RTAP"
inline constexpr std::uint16_t kWireVersion = 1;
inline constexpr const char* kServiceName = "rangesift";
inline constexpr std::size_t kMaxResults = 64;
inline constexpr std::size_t kMaxStages = 16;

enum class WireKind : std::uint16_t { fused = 1, segment = 2, result = 3, raw = 4 };

struct WireHeader {
  std::uint32_t magic = kWireMagic;
  std::uint16_t version = kWireVersion;
  WireKind kind = WireKind::fused;
  std::uint64_t sequence = 0;  // per service; gaps are samples this subscriber missed
  std::int64_t t_publish_ns = 0;
};

struct WireImage {
  std::uint64_t frame_id = 0;
  std::int64_t t_capture_ns = 0;
  std::int64_t t_dequeue_ns = 0;
  std::uint32_t camera_id = 0;
  std::uint8_t format = 0;  // PixelFormat
  std::uint8_t status = 0;  // FrameStatus
  std::uint16_t range_invalid_high = 0xffff;
  std::int32_t width = 0;
  std::int32_t height = 0;
  float range_unit_mm = 1.0f;
  std::uint32_t offset = 0;  // from the start of the sample; rows packed
  std::uint32_t bytes = 0;
  std::uint32_t reserved = 0;
};

struct WireFused {
  WireHeader header;
  std::uint64_t fused_id = 0;
  WireImage colour;
  WireImage range;
};

struct WireRaw {
  WireHeader header;
  std::uint16_t stream_id = 0;
  std::uint16_t reserved[3] = {};
  WireImage image;
};

struct WireSegment {
  WireHeader header;
  std::uint64_t fused_id = 0;
  std::uint32_t sid = 0;
  std::uint32_t bin = 0;
  float range_min_m = 0, range_max_m = 0, distance_m = 0;
  std::int32_t box[4] = {};  // x, y, width, height
  std::uint32_t pixel_count = 0;
  WireImage image;
};

struct WireResultEntry {
  std::uint32_t sid = 0;
  std::int32_t box[4] = {};
  float distance_m = 0;
  std::uint32_t votes = 0;
  char object[48] = {};  // NUL-terminated, empty = not recognised
};

struct WireStage {
  char name[24] = {};
  float fps = 0, p50_ms = 0, p99_ms = 0, max_ms = 0;
  std::uint64_t cycles = 0;
  std::uint64_t drops = 0;
};

struct WireResult {
  WireHeader header;
  std::uint64_t fused_id = 0;
  std::int64_t t_capture_ns = 0;
  std::int64_t t_result_ns = 0;
  std::uint32_t entry_count = 0;
  std::uint32_t stage_count = 0;
  WireResultEntry entries[kMaxResults];
  WireStage stages[kMaxStages];
};

inline void copy_name(char* dst, std::size_t cap, std::string_view src) noexcept {
  const std::size_t n = src.size() < cap - 1 ? src.size() : cap - 1;
  std::memcpy(dst, src.data(), n);
  dst[n] = '\0';
}

// Whether `img` lies inside a sample of `sample_bytes` and its size matches its format (bpp from the caller).
inline bool image_in_bounds(const WireImage& img, std::size_t sample_bytes, int bpp) noexcept {
  if (img.width < 0 || img.height < 0 || img.width > 16384 || img.height > 16384 || bpp <= 0) return false;
  const std::uint64_t need = std::uint64_t(img.width) * std::uint64_t(img.height) * std::uint64_t(bpp);
  return need == img.bytes && std::uint64_t(img.offset) + img.bytes <= sample_bytes;
}

}  // namespace rangesift::tap
