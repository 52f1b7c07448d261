#pragma once
// The on-disk layout of a `.rsdb` object database, version 1. Little-endian, fixed-size records, every section
// located by (offset, bytes) in the header so a reader can check each one against the file size before use.
//
//   [FileHeader 256 B][ObjectRecord x objects][string table][pad to 64][descriptors n x 128 B]
//   [descriptor object ids n x u32][keypoints n x 16 B]
//
// The checksum (XXH64) covers every byte of the file except the checksum field itself.
#include <bit>
#include <cstddef>
#include <cstdint>

namespace rangesift::db::format {

static_assert(std::endian::native == std::endian::little, "the .rsdb format is little-endian");

inline constexpr char kMagic[8] = {'R', 'S', 'D', 'B', '\r', '\n', '\x1a', '\n'};
inline constexpr std::uint32_t kVersion = 1;
inline constexpr std::uint32_t kDescriptorKindSift128U8 = 1;
inline constexpr std::size_t kDescriptorBytes = 128;
inline constexpr std::size_t kDescriptorAlign = 64;
inline constexpr std::size_t kChecksumOffset = 24;  // offsetof(FileHeader, checksum)

struct Section {
  std::uint64_t offset;
  std::uint64_t bytes;
};

// The SIFT parameters the descriptors were computed with, so `inspect` can show them and `add` can reuse them.
struct BuildParams {
  std::int32_t first_octave;
  std::int32_t octaves;  // 0 = all
  std::int32_t intervals;
  float sigma;
  float contrast_threshold;
  float edge_threshold;
  std::uint32_t reserved[2];
};
static_assert(sizeof(BuildParams) == 32);

struct FileHeader {
  char magic[8];
  std::uint32_t version;
  std::uint32_t header_bytes;
  std::uint64_t file_bytes;
  std::uint64_t checksum;
  std::uint32_t descriptor_kind;
  std::uint32_t descriptor_bytes;
  std::uint8_t octave_mode;  // OctaveMode
  std::uint8_t reserved0[3];
  float reference_distance_mm;  // 0 = images used at their own scale
  std::uint32_t object_count;
  std::uint32_t reserved1;
  std::uint64_t descriptor_count;
  std::uint64_t created_unix_s;
  BuildParams params;
  Section objects;
  Section strings;
  Section descriptors;
  Section descriptor_objects;
  Section keypoints;
  std::uint8_t reserved2[72];
};
static_assert(sizeof(FileHeader) == 256);
static_assert(offsetof(FileHeader, checksum) == kChecksumOffset);

struct ObjectRecord {
  std::uint32_t id;
  std::uint32_t name_offset;  // into the string table
  std::uint32_t name_bytes;
  std::uint32_t image_offset;
  std::uint32_t image_bytes;
  std::int32_t width;
  std::int32_t height;
  float distance_mm;  // distance the reference image was taken at; 0 = unknown
  std::uint32_t first_descriptor;
  std::uint32_t descriptor_count;
  std::uint32_t reserved[2];
};
static_assert(sizeof(ObjectRecord) == 48);

// Per-descriptor keypoint, for geometric verification.
struct KeypointRecord {
  float x;
  float y;
  float sigma;
  float angle;
};
static_assert(sizeof(KeypointRecord) == 16);

}  // namespace rangesift::db::format
