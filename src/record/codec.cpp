#include "record/codec.hpp"

#include <cstdio>

#include "record/bytes.hpp"
#include "record/crc32c.hpp"

#if RANGESIFT_WITH_ZSTD
#include <zstd.h>
#endif

namespace rangesift::record {

const char* to_string(StreamRole role) noexcept {
  switch (role) {
    case StreamRole::colour:
      return "colour";
    case StreamRole::range:
      return "range";
    case StreamRole::other:
      return "other";
  }
  return "?";
}

const char* to_string(Codec codec) noexcept {
  switch (codec) {
    case Codec::none:
      return "none";
    case Codec::zstd:
      return "zstd";
  }
  return "?";
}

// The names and sizes are base's (src/base/frame.hpp); a damaged file may hold a value outside the enum, which
// gets "?" and 0 bytes here so the reader can refuse it.
bool valid_pixel_format(std::uint8_t raw) noexcept { return raw <= static_cast<std::uint8_t>(PixelFormat::range_f32); }

const char* pixel_format_name(PixelFormat f) noexcept {
  return valid_pixel_format(static_cast<std::uint8_t>(f)) ? to_string(f).data() : "?";
}

int pixel_bytes(PixelFormat f) noexcept {
  return valid_pixel_format(static_cast<std::uint8_t>(f)) ? bytes_per_pixel(f) : 0;
}

void encode_file_header(std::vector<std::byte>& out) {
  for (auto c : kFileMagic) out.push_back(static_cast<std::byte>(c));
  ByteWriter w(out);
  w.u32(kFormatVersion);
  w.u32(0);
}

void encode_chunk_header(std::vector<std::byte>& out, const ChunkHeader& h) {
  const std::size_t start = out.size();
  ByteWriter w(out);
  w.u32(kChunkMagic);
  w.u32(static_cast<std::uint32_t>(h.type));
  w.u32(static_cast<std::uint32_t>(h.codec));
  w.u32(h.stored_size);
  w.u32(h.raw_size);
  w.u32(0);
  w.u64(h.sequence);
  w.u32(h.payload_crc);
  w.u32(crc32c(std::span<const std::byte>(out).subspan(start, kChunkHeaderBytes - 4)));
}

DecodeError decode_chunk_header(std::span<const std::byte> in, ChunkHeader& out, std::string& why) {
  ByteReader r(in.first(kChunkHeaderBytes));
  if (r.u32() != kChunkMagic) {
    why = "no chunk marker";
    return DecodeError::bad_magic;
  }
  const std::uint32_t type = r.u32();
  const std::uint32_t codec = r.u32();
  out.stored_size = r.u32();
  out.raw_size = r.u32();
  (void)r.u32();
  out.sequence = r.u64();
  out.payload_crc = r.u32();
  const std::uint32_t stored_crc = r.u32();
  const std::uint32_t crc = crc32c(in.first(kChunkHeaderBytes - 4));
  if (crc != stored_crc && !kCheckChecksums) {
    // fuzz builds only: let mutated headers reach the value checks below
  } else if (crc != stored_crc) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "chunk header checksum mismatch (stored 0x%08x, computed 0x%08x)", stored_crc, crc);
    why = buf;
    return DecodeError::bad_header_crc;
  }
  if (type < 1 || type > 3) {
    why = "unknown chunk type " + std::to_string(type);
    return DecodeError::bad_value;
  }
  if (codec > 1) {
    why = "unknown codec " + std::to_string(codec);
    return DecodeError::bad_value;
  }
  if (out.stored_size > kMaxChunkBytes || out.raw_size > kMaxChunkBytes) {
    why = "chunk size " + std::to_string(out.stored_size) + "/" + std::to_string(out.raw_size) + " above the limit";
    return DecodeError::bad_value;
  }
  out.type = static_cast<ChunkType>(type);
  out.codec = static_cast<Codec>(codec);
  if (out.codec == Codec::none && out.raw_size != out.stored_size) {
    why = "uncompressed chunk with raw size " + std::to_string(out.raw_size) + " != stored size " +
          std::to_string(out.stored_size);
    return DecodeError::bad_value;
  }
  return DecodeError::none;
}

void encode_header_payload(std::vector<std::byte>& out, const RecordingHeader& header) {
  ByteWriter w(out);
  w.u32(static_cast<std::uint32_t>(header.streams.size()));
  for (const auto& s : header.streams) {
    w.u16(s.id);
    w.u8(static_cast<std::uint8_t>(s.role));
    w.u8(static_cast<std::uint8_t>(s.format));
    w.u32(static_cast<std::uint32_t>(s.width));
    w.u32(static_cast<std::uint32_t>(s.height));
    w.f32(s.range_unit_mm);
    w.u16(s.range_invalid_high);
    w.u16(0);
    w.f64(s.intrinsics.fx);
    w.f64(s.intrinsics.fy);
    w.f64(s.intrinsics.cx);
    w.f64(s.intrinsics.cy);
    w.str(s.name);
    w.str(s.calibration);
  }
  w.str(header.config_text);
  w.str(header.source);
  w.i64(header.created_unix_ns);
}

namespace {
bool dimension_ok(std::uint32_t v) noexcept { return v <= static_cast<std::uint32_t>(kMaxDimension); }
}  // namespace

bool decode_header_payload(std::span<const std::byte> in, RecordingHeader& out, std::string& why) {
  ByteReader r(in);
  const std::uint32_t n = r.u32();
  if (!r.ok() || n > kMaxStreams) {
    why = "header: stream count " + std::to_string(n) + " invalid (at most " + std::to_string(kMaxStreams) + ")";
    return false;
  }
  out.streams.clear();
  for (std::uint32_t i = 0; i < n; ++i) {
    StreamInfo s;
    s.id = r.u16();
    const std::uint8_t role = r.u8();
    const std::uint8_t format = r.u8();
    const std::uint32_t w = r.u32();
    const std::uint32_t h = r.u32();
    s.range_unit_mm = r.f32();
    s.range_invalid_high = r.u16();
    (void)r.u16();
    s.intrinsics = {r.f64(), r.f64(), r.f64(), r.f64()};
    r.str(s.name, 4096);
    r.str(s.calibration, kMaxTextBytes);
    if (!r.ok()) {
      why = "header: stream " + std::to_string(i) + " cut short";
      return false;
    }
    if (role > 2 || !valid_pixel_format(format) || !dimension_ok(w) || !dimension_ok(h)) {
      why = "header: stream " + std::to_string(i) + " has invalid role/format/size (" + std::to_string(role) + "/" +
            std::to_string(format) + "/" + std::to_string(w) + "x" + std::to_string(h) + ")";
      return false;
    }
    if (out.find(s.id) != nullptr) {
      why = "header: stream id " + std::to_string(s.id) + " declared twice";
      return false;
    }
    s.role = static_cast<StreamRole>(role);
    s.format = static_cast<PixelFormat>(format);
    s.width = static_cast<std::int32_t>(w);
    s.height = static_cast<std::int32_t>(h);
    out.streams.push_back(std::move(s));
  }
  r.str(out.config_text, kMaxTextBytes);
  r.str(out.source, 4096);
  out.created_unix_ns = r.i64();
  if (!r.ok()) {
    why = "header: cut short after the stream table";
    return false;
  }
  return true;
}

void encode_frame_meta(std::vector<std::byte>& out, const FrameRecord& rec) {
  ByteWriter w(out);
  w.u16(rec.stream_id);
  w.u8(static_cast<std::uint8_t>(rec.format));
  w.u8(static_cast<std::uint8_t>(rec.status));
  w.u32(static_cast<std::uint32_t>(rec.width));
  w.u32(static_cast<std::uint32_t>(rec.height));
  w.u64(rec.frame_id);
  w.i64(rec.t_capture_ns);
  w.i64(rec.t_dequeue_ns);
  w.f32(rec.range_unit_mm);
  w.u16(rec.range_invalid_high);
  w.u16(0);
  w.u32(static_cast<std::uint32_t>(rec.image_bytes()));
}

bool decode_frame_payload(std::span<const std::byte> in, FrameRecord& meta, std::span<const std::byte>& image,
                          std::string& why) {
  ByteReader r(in);
  meta.stream_id = r.u16();
  const std::uint8_t format = r.u8();
  const std::uint8_t status = r.u8();
  const std::uint32_t w = r.u32();
  const std::uint32_t h = r.u32();
  meta.frame_id = r.u64();
  meta.t_capture_ns = r.i64();
  meta.t_dequeue_ns = r.i64();
  meta.range_unit_mm = r.f32();
  meta.range_invalid_high = r.u16();
  (void)r.u16();
  const std::uint32_t image_bytes = r.u32();
  if (!r.ok()) {
    why = "frame metadata cut short (" + std::to_string(in.size()) + " bytes)";
    return false;
  }
  if (!valid_pixel_format(format) || status > static_cast<std::uint8_t>(FrameStatus::timeout) || !dimension_ok(w) ||
      !dimension_ok(h)) {
    why = "frame metadata invalid (format " + std::to_string(format) + ", status " + std::to_string(status) +
          ", size " + std::to_string(w) + "x" + std::to_string(h) + ")";
    return false;
  }
  meta.format = static_cast<PixelFormat>(format);
  meta.status = static_cast<FrameStatus>(status);
  meta.width = static_cast<std::int32_t>(w);
  meta.height = static_cast<std::int32_t>(h);
  if (image_bytes != meta.image_bytes() || image_bytes != r.remaining()) {
    why = "frame image is " + std::to_string(r.remaining()) + " bytes, header says " + std::to_string(image_bytes) +
          ", " + std::to_string(w) + "x" + std::to_string(h) + " " + pixel_format_name(meta.format) + " needs " +
          std::to_string(meta.image_bytes());
    return false;
  }
  image = r.bytes(image_bytes);
  return true;
}

void encode_end_payload(std::vector<std::byte>& out, std::uint64_t records) {
  ByteWriter w(out);
  w.u64(records);
}

bool decode_end_payload(std::span<const std::byte> in, std::uint64_t& records, std::string& why) {
  ByteReader r(in);
  records = r.u64();
  if (!r.ok()) {
    why = "end marker cut short";
    return false;
  }
  return true;
}

#if RANGESIFT_WITH_ZSTD
bool zstd_available() noexcept { return true; }
bool zstd_compress(std::span<const std::byte> in, int level, std::vector<std::byte>& out) {
  const std::size_t start = out.size();
  out.resize(start + ZSTD_compressBound(in.size()));
  const std::size_t n = ZSTD_compress(out.data() + start, out.size() - start, in.data(), in.size(), level);
  if (ZSTD_isError(n)) {
    out.resize(start);
    return false;
  }
  out.resize(start + n);
  return true;
}
bool zstd_content_size_is(std::span<const std::byte> in, std::size_t raw_size) noexcept {
  return ZSTD_getFrameContentSize(in.data(), in.size()) == raw_size;
}
bool zstd_decompress(std::span<const std::byte> in, std::span<std::byte> out, std::string& why) {
  const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
  if (ZSTD_isError(n)) {
    why = std::string("zstd: ") + ZSTD_getErrorName(n);
    return false;
  }
  if (n != out.size()) {
    why = "zstd: decompressed " + std::to_string(n) + " bytes, expected " + std::to_string(out.size());
    return false;
  }
  return true;
}
#else
bool zstd_available() noexcept { return false; }
bool zstd_compress(std::span<const std::byte>, int, std::vector<std::byte>&) { return false; }
bool zstd_content_size_is(std::span<const std::byte>, std::size_t) noexcept { return true; }
bool zstd_decompress(std::span<const std::byte>, std::span<std::byte>, std::string& why) {
  why = "chunk is zstd-compressed but this build has no zstd (libzstd-dev)";
  return false;
}
#endif

}  // namespace rangesift::record
