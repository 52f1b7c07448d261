#include "record/writer.hpp"

#include <fcntl.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>

#include "base/log.hpp"
#include "base/posix.hpp"
#include "record/codec.hpp"
#include "record/crc32c.hpp"

namespace rangesift::record {

Writer::Writer(Key, std::string path, int fd, RecordingHeader header, const WriterOptions& options)
    : path_(std::move(path)), fd_(fd), header_(std::move(header)), options_(options) {
  buffer_.reserve(options_.buffer_bytes);
}

Writer::~Writer() {
  if (auto s = close(); !s) RS_LOG(err, "record", "%s", s.error().message().c_str());
}

Result<std::unique_ptr<Writer>> Writer::create(const std::string& path, const RecordingHeader& header,
                                               const WriterOptions& options) {
  if (options.codec == Codec::zstd && !zstd_available()) {
    return fail(Errc::unsupported, path + ": zstd compression requested but this build has no zstd");
  }
  for (const auto& s : header.streams) {
    if (s.width < 0 || s.height < 0 || s.width > kMaxDimension || s.height > kMaxDimension) {
      return fail(Errc::invalid_argument, path + ": stream '" + s.name + "' size " + std::to_string(s.width) + "x" +
                                              std::to_string(s.height) + " out of range");
    }
  }
  auto fd = posix_call("open(" + path + ")",
                       [&] { return ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644); });
  if (!fd) return std::unexpected(fd.error());
  auto w = std::make_unique<Writer>(Key{}, path, *fd, header, options);
  std::vector<std::byte> head;
  encode_file_header(head);
  std::vector<std::byte> payload;
  encode_header_payload(payload, header);
  ChunkHeader h{ChunkType::header,
                Codec::none,
                static_cast<std::uint32_t>(payload.size()),
                static_cast<std::uint32_t>(payload.size()),
                0,
                crc32c(payload)};
  encode_chunk_header(head, h);
  head.insert(head.end(), payload.begin(), payload.end());
  if (auto s = w->write_all(head); !s) return std::unexpected(s.error());
  // The header must survive even if nothing else does.
  if (auto s = posix_call("fdatasync(" + path + ")", [&] { return ::fdatasync(*fd); }); !s) {
    return std::unexpected(s.error());
  }
  return w;
}

Status Writer::write_all(std::span<const std::byte> data) {
  while (!data.empty()) {
    auto n = posix_call("write(" + path_ + ")", [&] { return ::write(fd_, data.data(), data.size()); });
    if (!n) {
      failed_ = true;
      return std::unexpected(n.error());
    }
    data = data.subspan(static_cast<std::size_t>(*n));
    written_ += static_cast<std::uint64_t>(*n);
  }
  return {};
}

Status Writer::write_chunk_direct(std::span<const std::byte> head, std::span<const std::byte> body) {
  // Two pieces in one system call for the common case; partial writes fall back to write_all.
  iovec iov[2] = {{const_cast<std::byte*>(head.data()), head.size()},
                  {const_cast<std::byte*>(body.data()), body.size()}};
  auto n = posix_call("writev(" + path_ + ")", [&] { return ::writev(fd_, iov, 2); });
  if (!n) {
    failed_ = true;
    return std::unexpected(n.error());
  }
  auto done = static_cast<std::size_t>(*n);
  written_ += done;
  if (done < head.size()) {
    if (auto s = write_all(head.subspan(done)); !s) return s;
    return write_all(body);
  }
  return write_all(body.subspan(done - head.size()));
}

Status Writer::append(const FrameRecord& rec, std::span<const std::byte> image, std::size_t stride) {
  if (fd_ < 0) return fail(Errc::invalid_argument, path_ + ": append after close");
  if (failed_) return fail(Errc::io, path_ + ": an earlier write failed");
  const StreamInfo* stream = header_.find(rec.stream_id);
  if (stream == nullptr) {
    return fail(Errc::invalid_argument, path_ + ": stream id " + std::to_string(rec.stream_id) + " not in the header");
  }
  const int bpp = pixel_bytes(rec.format);
  if (bpp == 0 || rec.width < 0 || rec.height < 0 || rec.width > kMaxDimension || rec.height > kMaxDimension) {
    return fail(Errc::invalid_argument, path_ + ": frame " + std::to_string(rec.frame_id) + " has invalid size/format");
  }
  const std::size_t row = static_cast<std::size_t>(rec.width) * static_cast<std::size_t>(bpp);
  if (stride == 0) stride = row;
  const auto rows = static_cast<std::size_t>(rec.height);
  if (stride < row || (rows > 0 && image.size() < stride * (rows - 1) + row)) {
    return fail(Errc::invalid_argument, path_ + ": frame " + std::to_string(rec.frame_id) + " image is " +
                                            std::to_string(image.size()) + " bytes, too small for " +
                                            std::to_string(rec.width) + "x" + std::to_string(rec.height));
  }
  const std::size_t image_bytes = row * rows;
  const bool packed = stride == row;

  scratch_.clear();
  encode_frame_meta(scratch_, rec);
  const std::size_t meta_bytes = scratch_.size();
  std::span<const std::byte> body;  // what follows the metadata in the stored payload (codec none)
  Codec codec = options_.codec;
  if (codec == Codec::zstd || !packed) {
    for (std::size_t y = 0; y < rows; ++y) {
      auto r = image.subspan(y * stride, row);
      scratch_.insert(scratch_.end(), r.begin(), r.end());
    }
  } else {
    body = image.first(image_bytes);
  }
  std::span<const std::byte> stored_meta;
  if (codec == Codec::zstd) {
    packed_.clear();
    if (!zstd_compress(scratch_, options_.zstd_level, packed_) || packed_.size() >= scratch_.size()) {
      codec = Codec::none;  // incompressible: store raw
    }
  }
  std::span<const std::byte> stored;  // the full stored payload if it is one piece
  if (codec == Codec::zstd) {
    stored = packed_;
  } else if (!body.empty()) {
    stored_meta = std::span<const std::byte>(scratch_).first(meta_bytes);
  } else {
    stored = scratch_;
  }
  const std::size_t raw_size = meta_bytes + image_bytes;
  const std::size_t stored_size = stored_meta.empty() ? stored.size() : meta_bytes + body.size();
  if (raw_size > kMaxChunkBytes) {
    return fail(Errc::invalid_argument, path_ + ": frame " + std::to_string(rec.frame_id) + " too large to record");
  }
  ChunkHeader h;
  h.type = ChunkType::frame;
  h.codec = codec;
  h.stored_size = static_cast<std::uint32_t>(stored_size);
  h.raw_size = static_cast<std::uint32_t>(raw_size);
  h.sequence = records_;
  h.payload_crc = stored_meta.empty() ? crc32c(stored) : crc32c(body, crc32c(stored_meta));

  const std::size_t chunk_bytes = kChunkHeaderBytes + stored_size;
  if (buffer_.size() + chunk_bytes > options_.buffer_bytes) {
    if (auto s = flush(); !s) return s;
  }
  if (chunk_bytes <= options_.buffer_bytes) {
    encode_chunk_header(buffer_, h);
    if (stored_meta.empty()) {
      buffer_.insert(buffer_.end(), stored.begin(), stored.end());
    } else {
      buffer_.insert(buffer_.end(), stored_meta.begin(), stored_meta.end());
      buffer_.insert(buffer_.end(), body.begin(), body.end());
    }
  } else {
    // Larger than the buffer: header+metadata in one piece, the image straight from the caller's memory. The
    // buffer was flushed just above, so it serves as the piece for the header.
    std::vector<std::byte>& head = buffer_;
    head.clear();
    encode_chunk_header(head, h);
    if (stored_meta.empty()) {
      if (auto s = write_chunk_direct(head, stored); !s) return s;
    } else {
      head.insert(head.end(), stored_meta.begin(), stored_meta.end());
      if (auto s = write_chunk_direct(head, body); !s) return s;
    }
    head.clear();
  }
  ++records_;
  return {};
}

Status Writer::flush() {
  if (fd_ < 0) return {};
  if (!buffer_.empty()) {
    auto s = write_all(buffer_);
    buffer_.clear();
    if (!s) return s;
  }
  if (options_.sync_on_flush) {
    if (auto s = posix_call("fdatasync(" + path_ + ")", [&] { return ::fdatasync(fd_); }); !s) {
      return std::unexpected(s.error());
    }
  }
  return {};
}

Status Writer::close() {
  if (fd_ < 0) return {};
  Status result = flush();
  if (result && !failed_) {
    std::vector<std::byte> end;
    std::vector<std::byte> payload;
    encode_end_payload(payload, records_);
    ChunkHeader h{ChunkType::end,
                  Codec::none,
                  static_cast<std::uint32_t>(payload.size()),
                  static_cast<std::uint32_t>(payload.size()),
                  records_,
                  crc32c(payload)};
    encode_chunk_header(end, h);
    end.insert(end.end(), payload.begin(), payload.end());
    result = write_all(end);
    if (result) {
      if (auto s = posix_call("fsync(" + path_ + ")", [&] { return ::fsync(fd_); }); !s) {
        result = std::unexpected(s.error());
      }
    }
  }
  ::close(fd_);
  fd_ = -1;
  return result;
}

}  // namespace rangesift::record
