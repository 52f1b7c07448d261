#pragma once
// Encoding and decoding of chunk payloads (header, frame metadata, end marker) and chunk headers.
// Decoders take untrusted bytes: they check every length and value and say what was wrong.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "record/format.hpp"

namespace rangesift::record {

struct ChunkHeader {
  ChunkType type = ChunkType::frame;
  Codec codec = Codec::none;
  std::uint32_t stored_size = 0;
  std::uint32_t raw_size = 0;
  std::uint64_t sequence = 0;
  std::uint32_t payload_crc = 0;
};

void encode_file_header(std::vector<std::byte>& out);
// Appends a chunk header; its own CRC is computed here.
void encode_chunk_header(std::vector<std::byte>& out, const ChunkHeader& h);
void encode_header_payload(std::vector<std::byte>& out, const RecordingHeader& header);
void encode_frame_meta(std::vector<std::byte>& out, const FrameRecord& rec);
void encode_end_payload(std::vector<std::byte>& out, std::uint64_t records);

enum class DecodeError { none, bad_magic, bad_header_crc, bad_value };
DecodeError decode_chunk_header(std::span<const std::byte> in, ChunkHeader& out, std::string& why);
bool decode_header_payload(std::span<const std::byte> in, RecordingHeader& out, std::string& why);
// The metadata of a frame payload; `image` is what follows it (length checked against the metadata).
bool decode_frame_payload(std::span<const std::byte> in, FrameRecord& meta, std::span<const std::byte>& image,
                          std::string& why);
bool decode_end_payload(std::span<const std::byte> in, std::uint64_t& records, std::string& why);

// zstd, if this build has it. compress() appends to `out`; decompress() writes exactly `raw_size` bytes.
bool zstd_available() noexcept;
bool zstd_compress(std::span<const std::byte> in, int level, std::vector<std::byte>& out);
// Whether a zstd frame declares `raw_size` bytes of content (checked before allocating for it).
bool zstd_content_size_is(std::span<const std::byte> in, std::size_t raw_size) noexcept;
bool zstd_decompress(std::span<const std::byte> in, std::span<std::byte> out, std::string& why);

}  // namespace rangesift::record
