#pragma once
// Reads a recording file (memory-mapped, read-only). Damage never crashes the reader: next() stops at the first
// bad or missing record and message() says which record, at which byte, and why.
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "base/error.hpp"
#include "record/parser.hpp"

namespace rangesift::record {

// What a full pass over a file found.
struct ScanReport {
  ParseStatus status = ParseStatus::end;  // end, unclosed, truncated or corrupt
  std::string message;                    // names the record and byte offset where reading stopped
  std::uint64_t good_records = 0;         // records 0 .. good_records-1 are intact
  std::map<std::uint16_t, std::uint64_t> per_stream;
  Nanos first_capture_ns = 0;
  Nanos last_capture_ns = 0;
  std::uint64_t image_bytes = 0;
  [[nodiscard]] bool damaged() const noexcept { return is_damage(status); }
  // "none" if no record is readable.
  [[nodiscard]] std::string last_good() const {
    return good_records == 0 ? std::string("none") : std::to_string(good_records - 1);
  }
};

class Reader {
 public:
  // Fails (naming the file) if it cannot be mapped, is no recording, has another version or a damaged header.
  static Result<std::unique_ptr<Reader>> open(const std::string& path);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  [[nodiscard]] const RecordingHeader& header() const noexcept { return parser_.header(); }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  [[nodiscard]] std::size_t file_bytes() const noexcept { return size_; }

  // ok: `out` holds the next frame (its image points into the mapping, valid while the Reader lives, or into
  // a scratch buffer until the next call if compressed). Anything else ends the pass; see message().
  ParseStatus next(FrameView& out) { return parser_.next(out); }
  // "<path>: record N at byte B: why".
  [[nodiscard]] std::string message() const { return path_ + ": " + parser_.message(); }
  void rewind() noexcept { parser_.rewind(); }
  // Records returned by next() since the last rewind.
  [[nodiscard]] std::uint64_t records() const noexcept { return parser_.records(); }

  // Reads every record once (checksums included) and rewinds.
  ScanReport scan();

  // Only open() makes Readers (the passkey keeps the constructor usable by make_unique but not by callers).
  class Key {
    friend class Reader;
    Key() = default;
  };
  Reader(Key, std::string path, const std::byte* data, std::size_t size);

 private:
  std::string path_;
  const std::byte* data_;
  std::size_t size_;
  Parser parser_;
};

}  // namespace rangesift::record
