#pragma once
// Walks a recording held in memory (an mmap of the file, or a fuzzer's input), one chunk at a time. Never reads
// outside the span, never trusts a length it has not checked, and classifies every stop: a clean end, a file cut
// short (power loss: everything before is good), or damage (checksum, marker or value wrong).
// Plain status values instead of Result<> so this part builds with any C++20 compiler (the libFuzzer target).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "record/codec.hpp"
#include "record/format.hpp"

namespace rangesift::record {

enum class ParseStatus {
  ok,               // a frame was returned
  end,              // clean end: the end marker, matching the record count
  unclosed,         // the file ends on a chunk boundary without an end marker (writer stopped before close)
  truncated,        // the file ends inside a chunk (cut mid-record)
  corrupt,          // a checksum, marker or value is wrong
  bad_version,      // a recording of a version this build does not read
  not_a_recording,  // no file magic
};
const char* to_string(ParseStatus s) noexcept;
[[nodiscard]] inline bool is_damage(ParseStatus s) noexcept {
  return s == ParseStatus::corrupt || s == ParseStatus::bad_version || s == ParseStatus::not_a_recording;
}

struct FrameView {
  FrameRecord meta;
  std::span<const std::byte> image;  // valid until the next call of next()
  std::uint64_t index = 0;           // 0-based record index in the file
  std::size_t offset = 0;            // byte offset of the record's chunk
};

class Parser {
 public:
  explicit Parser(std::span<const std::byte> file) noexcept : file_(file) {}

  // Reads the file header and the header chunk. Anything but ok is final.
  ParseStatus begin();
  [[nodiscard]] const RecordingHeader& header() const noexcept { return header_; }

  // The next frame record. On anything but ok, `message()` names the record index and byte offset.
  ParseStatus next(FrameView& out);

  // Frames returned so far (= index of the next one).
  [[nodiscard]] std::uint64_t records() const noexcept { return records_; }
  [[nodiscard]] std::size_t offset() const noexcept { return offset_; }
  [[nodiscard]] const std::string& message() const noexcept { return message_; }
  [[nodiscard]] std::uint32_t version() const noexcept { return version_; }

  // Back to the first frame record (after begin() succeeded).
  void rewind() noexcept;

 private:
  ParseStatus stop(ParseStatus s, std::string why);
  // Reads the chunk at offset_: header checks, payload checksum, decompression. On ok, `payload` is the raw
  // payload and offset_ has moved past the chunk.
  ParseStatus read_chunk(ChunkHeader& h, std::span<const std::byte>& payload);

  std::span<const std::byte> file_;
  RecordingHeader header_;
  std::vector<std::byte> scratch_;  // decompressed payloads
  std::string message_;
  std::size_t offset_ = 0;
  std::size_t first_frame_offset_ = 0;
  std::uint64_t records_ = 0;
  std::uint32_t version_ = 0;
  bool finished_ = false;
  ParseStatus final_ = ParseStatus::ok;
};

}  // namespace rangesift::record
