#include "record/parser.hpp"

#include <cstdio>
#include <cstring>

#include "record/bytes.hpp"
#include "record/crc32c.hpp"

namespace rangesift::record {

const char* to_string(ParseStatus s) noexcept {
  switch (s) {
    case ParseStatus::ok:
      return "ok";
    case ParseStatus::end:
      return "complete";
    case ParseStatus::unclosed:
      return "unclosed";
    case ParseStatus::truncated:
      return "truncated";
    case ParseStatus::corrupt:
      return "corrupt";
    case ParseStatus::bad_version:
      return "unsupported version";
    case ParseStatus::not_a_recording:
      return "not a recording";
  }
  return "?";
}

ParseStatus Parser::stop(ParseStatus s, std::string why) {
  message_ = std::move(why);
  finished_ = true;
  final_ = s;
  return s;
}

ParseStatus Parser::begin() {
  finished_ = false;
  records_ = 0;
  offset_ = 0;
  if (file_.size() < kFileHeaderBytes || std::memcmp(file_.data(), kFileMagic.data(), kFileMagic.size()) != 0) {
    return stop(ParseStatus::not_a_recording, "not a rangesift recording (no RSREC file marker)");
  }
  ByteReader r(file_.subspan(kFileMagic.size(), 8));
  version_ = r.u32();
  if (version_ != kFormatVersion) {
    return stop(ParseStatus::bad_version, "recording format version " + std::to_string(version_) +
                                              ", this build reads version " + std::to_string(kFormatVersion));
  }
  offset_ = kFileHeaderBytes;
  ChunkHeader h;
  std::span<const std::byte> payload;
  const ParseStatus s = read_chunk(h, payload);
  if (s != ParseStatus::ok) {
    // Even a cleanly cut file is unusable without its header.
    const ParseStatus why = (s == ParseStatus::unclosed) ? ParseStatus::truncated : s;
    return stop(why, "header chunk: " + message_);
  }
  if (h.type != ChunkType::header) return stop(ParseStatus::corrupt, "first chunk is not the header chunk");
  std::string why;
  if (!decode_header_payload(payload, header_, why)) return stop(ParseStatus::corrupt, why);
  first_frame_offset_ = offset_;
  return ParseStatus::ok;
}

void Parser::rewind() noexcept {
  offset_ = first_frame_offset_;
  records_ = 0;
  finished_ = false;
  final_ = ParseStatus::ok;
  message_.clear();
}

ParseStatus Parser::read_chunk(ChunkHeader& h, std::span<const std::byte>& payload) {
  const std::size_t at = offset_;
  const std::size_t left = file_.size() - offset_;
  auto where = [&] { return "at byte " + std::to_string(at); };
  if (left == 0) {
    message_ = "file ends " + where() + " without an end marker";
    return ParseStatus::unclosed;
  }
  if (left < kChunkHeaderBytes) {
    message_ = "file ends inside a chunk header " + where() + " (" + std::to_string(left) + " of " +
               std::to_string(kChunkHeaderBytes) + " bytes)";
    return ParseStatus::truncated;
  }
  std::string why;
  if (decode_chunk_header(file_.subspan(offset_, kChunkHeaderBytes), h, why) != DecodeError::none) {
    message_ = why + " " + where();
    return ParseStatus::corrupt;
  }
  if (left - kChunkHeaderBytes < h.stored_size) {
    message_ = "file ends inside a chunk " + where() + " (" + std::to_string(left - kChunkHeaderBytes) + " of " +
               std::to_string(h.stored_size) + " payload bytes)";
    return ParseStatus::truncated;
  }
  const auto stored = file_.subspan(offset_ + kChunkHeaderBytes, h.stored_size);
  const std::uint32_t crc = crc32c(stored);
  if (crc != h.payload_crc && kCheckChecksums) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "payload checksum mismatch (stored 0x%08x, computed 0x%08x) ", h.payload_crc, crc);
    message_ = buf + where();
    return ParseStatus::corrupt;
  }
  if (h.codec == Codec::zstd) {
    if (!zstd_content_size_is(stored, h.raw_size)) {
      message_ = "compressed payload does not declare its " + std::to_string(h.raw_size) + " bytes " + where();
      return ParseStatus::corrupt;
    }
    scratch_.resize(h.raw_size);
    if (!zstd_decompress(stored, scratch_, why)) {
      message_ = why + " " + where();
      return ParseStatus::corrupt;
    }
    payload = scratch_;
  } else {
    payload = stored;
  }
  offset_ += kChunkHeaderBytes + h.stored_size;
  return ParseStatus::ok;
}

ParseStatus Parser::next(FrameView& out) {
  if (finished_) return final_;
  const std::size_t at = offset_;
  const std::string rec = "record " + std::to_string(records_);
  ChunkHeader h;
  std::span<const std::byte> payload;
  const ParseStatus s = read_chunk(h, payload);
  if (s != ParseStatus::ok) return stop(s, rec + ": " + message_);
  std::string why;
  switch (h.type) {
    case ChunkType::frame: {
      if (h.sequence != records_) {
        return stop(ParseStatus::corrupt, rec + " at byte " + std::to_string(at) + ": sequence number " +
                                              std::to_string(h.sequence) + " out of order");
      }
      if (!decode_frame_payload(payload, out.meta, out.image, why)) {
        return stop(ParseStatus::corrupt, rec + " at byte " + std::to_string(at) + ": " + why);
      }
      if (header_.find(out.meta.stream_id) == nullptr) {
        return stop(ParseStatus::corrupt, rec + " at byte " + std::to_string(at) + ": stream id " +
                                              std::to_string(out.meta.stream_id) + " is not in the header");
      }
      out.index = records_++;
      out.offset = at;
      return ParseStatus::ok;
    }
    case ChunkType::end: {
      std::uint64_t n = 0;
      if (!decode_end_payload(payload, n, why) || n != records_) {
        return stop(ParseStatus::corrupt, "end marker at byte " + std::to_string(at) + " counts " + std::to_string(n) +
                                              " records, the file has " + std::to_string(records_));
      }
      if (offset_ != file_.size()) {
        return stop(ParseStatus::corrupt, std::to_string(file_.size() - offset_) + " bytes after the end marker");
      }
      return stop(ParseStatus::end, "complete: " + std::to_string(records_) + " records");
    }
    case ChunkType::header:
      return stop(ParseStatus::corrupt, rec + " at byte " + std::to_string(at) + ": a second header chunk");
  }
  return stop(ParseStatus::corrupt, rec + ": unknown chunk type");
}

}  // namespace rangesift::record
