#include "record/reader.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/posix.hpp"

namespace rangesift::record {

Reader::Reader(Key, std::string path, const std::byte* data, std::size_t size)
    : path_(std::move(path)), data_(data), size_(size), parser_(std::span<const std::byte>(data, size)) {}

Reader::~Reader() {
  if (data_ != nullptr && size_ > 0) munmap(const_cast<std::byte*>(data_), size_);
}

Result<std::unique_ptr<Reader>> Reader::open(const std::string& path) {
  auto fd = posix_call("open(" + path + ")", [&] { return ::open(path.c_str(), O_RDONLY | O_CLOEXEC); });
  if (!fd) return std::unexpected(fd.error());
  struct stat st {};
  if (fstat(*fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(*fd);
    return fail(Errc::bad_input, path + ": not a regular file");
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  const std::byte* data = nullptr;
  if (size > 0) {
    void* p = mmap(nullptr, size, PROT_READ, MAP_PRIVATE, *fd, 0);
    if (p == MAP_FAILED) {
      const int e = errno;
      ::close(*fd);
      return fail(Errc::io, "mmap(" + path + ")", e);
    }
    madvise(p, size, MADV_SEQUENTIAL);
    data = static_cast<const std::byte*>(p);
  }
  ::close(*fd);
  auto reader = std::make_unique<Reader>(Key{}, path, data, size);
  const ParseStatus s = reader->parser_.begin();
  if (s != ParseStatus::ok) {
    const Errc code = s == ParseStatus::bad_version ? Errc::unsupported : Errc::bad_input;
    return fail(code, reader->message());
  }
  return reader;
}

ScanReport Reader::scan() {
  rewind();
  ScanReport report;
  FrameView f;
  ParseStatus s;
  while ((s = next(f)) == ParseStatus::ok) {
    ++report.per_stream[f.meta.stream_id];
    if (report.good_records == 0) report.first_capture_ns = f.meta.t_capture_ns;
    report.last_capture_ns = f.meta.t_capture_ns;
    report.image_bytes += f.image.size();
    ++report.good_records;
  }
  report.status = s;
  report.message = message();
  rewind();
  return report;
}

}  // namespace rangesift::record
