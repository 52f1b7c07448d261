#pragma once
// Appends frame records to a recording. Each record is a self-contained chunk (header + checksums) and is
// written whole or not at all from the reader's point of view: a cut anywhere leaves every complete record
// readable. Buffering is bounded (`buffer_bytes`); a record larger than the buffer goes straight to the file.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "base/error.hpp"
#include "record/format.hpp"

namespace rangesift::record {

struct WriterOptions {
  Codec codec = Codec::none;
  int zstd_level = 1;
  std::size_t buffer_bytes = 4u << 20;  // records are written once this much is pending
  bool sync_on_flush = false;           // fdatasync() on every flush (slower, survives power loss sooner)
};

class Writer {
 public:
  // Creates (truncates) `path` and writes the file header and the header chunk.
  static Result<std::unique_ptr<Writer>> create(const std::string& path, const RecordingHeader& header,
                                                const WriterOptions& options = {});
  ~Writer();  // closes (errors only logged); call close() to see them
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // `image` holds rec.height rows of `stride` bytes (0 = packed); only width*bpp bytes of each row are stored.
  // The stream must be in the header and the image large enough, else Errc::invalid_argument.
  Status append(const FrameRecord& rec, std::span<const std::byte> image, std::size_t stride = 0);
  // Writes what is buffered (and fdatasync()s if sync_on_flush).
  Status flush();
  // Flushes, writes the end marker, fsync()s and closes. Idempotent.
  Status close();

  [[nodiscard]] std::uint64_t records() const noexcept { return records_; }
  // Bytes in the file plus bytes still buffered.
  [[nodiscard]] std::uint64_t bytes() const noexcept { return written_ + buffer_.size(); }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

  class Key {
    friend class Writer;
    Key() = default;
  };
  Writer(Key, std::string path, int fd, RecordingHeader header, const WriterOptions& options);

 private:
  Status write_all(std::span<const std::byte> data);
  Status write_chunk_direct(std::span<const std::byte> head, std::span<const std::byte> body);

  std::string path_;
  int fd_;
  RecordingHeader header_;
  WriterOptions options_;
  std::vector<std::byte> buffer_;   // pending whole chunks
  std::vector<std::byte> scratch_;  // raw payload (packing, compression input)
  std::vector<std::byte> packed_;   // compressed payload
  std::uint64_t records_ = 0;
  std::uint64_t written_ = 0;
  bool failed_ = false;
};

}  // namespace rangesift::record
