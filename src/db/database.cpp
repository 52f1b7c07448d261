#include "db/database.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstring>
#include <utility>

#include "base/posix.hpp"
#include "db/checksum.hpp"

namespace rangesift::db {

std::string_view to_string(OctaveMode mode) noexcept { return mode == OctaveMode::single ? "single" : "multi"; }

namespace {

std::string fmt(const char* f, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, args...);
  return buf;
}

// Section check: inside the file, after the header, aligned, and exactly `expected` bytes.
Status check_section(const format::Section& s, const char* what, std::uint64_t expected, std::size_t align,
                     std::uint64_t header_bytes, std::uint64_t file_bytes) {
  if (s.bytes != expected)
    return fail(Errc::bad_input, fmt("counts do not add up: %s section has %" PRIu64 " bytes, the counts need %" PRIu64,
                                     what, s.bytes, expected));
  if (s.offset < header_bytes || s.offset > file_bytes || s.bytes > file_bytes - s.offset)
    return fail(Errc::bad_input, fmt("%s section [%" PRIu64 ", +%" PRIu64 ") lies outside the file (%" PRIu64 " bytes)",
                                     what, s.offset, s.bytes, file_bytes));
  if (s.offset % align != 0)
    return fail(Errc::bad_input, fmt("%s section offset %" PRIu64 " is not %zu-byte aligned", what, s.offset, align));
  return {};
}

}  // namespace

Result<Database> Database::open(const std::string& path, OpenOptions options) {
  auto fd = posix_call("open(" + path + ")", [&] { return ::open(path.c_str(), O_RDONLY | O_CLOEXEC); });
  if (!fd) return std::unexpected(fd.error());
  struct stat st {};
  if (::fstat(*fd, &st) != 0) {
    int e = errno;
    ::close(*fd);
    return fail(Errc::io, "fstat(" + path + ")", e);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(*fd);
    return fail(Errc::bad_input, path + ": not a regular file");
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size < sizeof(format::FileHeader)) {
    ::close(*fd);
    return fail(Errc::bad_input, fmt("%s: file is truncated: %zu bytes, smaller than the %zu-byte header", path.c_str(),
                                     size, sizeof(format::FileHeader)));
  }
  void* map = ::mmap(nullptr, size, PROT_READ, MAP_SHARED, *fd, 0);
  const int map_errno = errno;
  ::close(*fd);
  if (map == MAP_FAILED) return fail(Errc::io, "mmap(" + path + ")", map_errno);
  auto db = parse(static_cast<const std::uint8_t*>(map), size, path, options);
  if (!db) {
    ::munmap(map, size);
    return db;
  }
  db->map_ = map;
  db->map_bytes_ = size;
  return db;
}

Result<Database> Database::view(const std::uint8_t* bytes, std::size_t size, std::string name, OpenOptions options) {
  return parse(bytes, size, std::move(name), options);
}

Result<Database> Database::parse(const std::uint8_t* bytes, std::size_t size, std::string name, OpenOptions options) {
  auto bad = [&name](std::string what) { return fail(Errc::bad_input, name + ": " + what); };
  if (size < sizeof(format::FileHeader))
    return bad(fmt("file is truncated: %zu bytes, smaller than the %zu-byte header", size, sizeof(format::FileHeader)));
  format::FileHeader h;
  std::memcpy(&h, bytes, sizeof h);
  if (std::memcmp(h.magic, format::kMagic, sizeof h.magic) != 0) return bad("wrong magic: not a rangesift database");
  if (h.version > format::kVersion)
    return bad(fmt("format version %u is newer than this build supports (%u): update rangesift", h.version,
                   format::kVersion));
  if (h.version == 0) return bad("format version 0 is invalid");
  if (h.header_bytes != sizeof(format::FileHeader) )
    return bad(fmt("header size %u, expected %zu", h.header_bytes, sizeof(format::FileHeader)));
  if (h.file_bytes != size)
    return bad(fmt(h.file_bytes > size ? "file is truncated: header says %" PRIu64 " bytes, file has %zu"
                                       : "file size mismatch: header says %" PRIu64 " bytes, file has %zu",
                   h.file_bytes, size));
  if (h.descriptor_kind != format::kDescriptorKindSift128U8 || h.descriptor_bytes != format::kDescriptorBytes)
    return bad(fmt("unsupported descriptor kind %u with %u bytes (this build reads SIFT-128 uint8)", h.descriptor_kind,
                   h.descriptor_bytes));
  if (h.octave_mode > static_cast<std::uint8_t>(OctaveMode::single))
    return bad(fmt("invalid octave mode %u", h.octave_mode));
  if (!std::isfinite(h.reference_distance_mm) || h.reference_distance_mm < 0)
    return bad(fmt("invalid reference distance %g mm", static_cast<double>(h.reference_distance_mm)));
  // Descriptor ids are uint32 in the object table; anything larger cannot be described consistently.
  if (h.descriptor_count > UINT32_MAX) return bad(fmt("descriptor count %" PRIu64 " exceeds 2^32-1", h.descriptor_count));
  const std::uint64_t n = h.descriptor_count;
  const std::uint64_t fb = h.file_bytes;
  if (auto s = check_section(h.objects, "object table", std::uint64_t{h.object_count} * sizeof(format::ObjectRecord),
                             8, h.header_bytes, fb);
      !s)
    return std::unexpected(s.error().context(name));
  if (auto s = check_section(h.strings, "string table", h.strings.bytes, 1, h.header_bytes, fb); !s)
    return std::unexpected(s.error().context(name));
  if (auto s = check_section(h.descriptors, "descriptor", n * format::kDescriptorBytes, format::kDescriptorAlign,
                             h.header_bytes, fb);
      !s)
    return std::unexpected(s.error().context(name));
  if (auto s = check_section(h.descriptor_objects, "descriptor object id", n * 4, 4, h.header_bytes, fb); !s)
    return std::unexpected(s.error().context(name));
  if (auto s = check_section(h.keypoints, "keypoint", n * sizeof(format::KeypointRecord), 4, h.header_bytes, fb); !s)
    return std::unexpected(s.error().context(name));
  // Sections must not overlap: each one is used as a distinct typed array.
  {
    const format::Section* secs[] = {&h.objects, &h.strings, &h.descriptors, &h.descriptor_objects, &h.keypoints};
    std::sort(std::begin(secs), std::end(secs), [](auto* a, auto* b) { return a->offset < b->offset; });
    for (std::size_t i = 1; i < std::size(secs); ++i)
      if (secs[i - 1]->bytes != 0 && secs[i]->bytes != 0 && secs[i - 1]->offset + secs[i - 1]->bytes > secs[i]->offset)
        return bad(fmt("sections overlap at offset %" PRIu64, secs[i]->offset));
  }
  if (options.verify_checksum) {
    const std::uint64_t sum = file_checksum(bytes, size);
    if (sum != h.checksum)
      return bad(fmt("checksum mismatch: stored %016" PRIx64 ", computed %016" PRIx64 " (file is corrupt)", h.checksum,
                     sum));
  }

  Database db;
  db.path_ = name;
  db.base_ = bytes;
  db.size_ = size;
  db.descriptor_count_ = static_cast<std::size_t>(n);
  db.descriptors_ = bytes + h.descriptors.offset;
  db.descriptor_objects_ = reinterpret_cast<const std::uint32_t*>(bytes + h.descriptor_objects.offset);
  db.keypoints_ = reinterpret_cast<const KeypointRecord*>(bytes + h.keypoints.offset);
  db.octave_mode_ = static_cast<OctaveMode>(h.octave_mode);
  db.reference_distance_mm_ = h.reference_distance_mm;
  db.params_ = h.params;
  db.version_ = h.version;
  db.checksum_ = h.checksum;
  db.created_unix_s_ = h.created_unix_s;

  const char* strings = reinterpret_cast<const char*>(bytes + h.strings.offset);
  db.objects_.reserve(h.object_count);
  db.id_index_.reserve(h.object_count);
  std::uint64_t next_descriptor = 0;
  for (std::uint32_t i = 0; i < h.object_count; ++i) {
    format::ObjectRecord r;
    std::memcpy(&r, bytes + h.objects.offset + std::uint64_t{i} * sizeof r, sizeof r);
    if (std::uint64_t{r.name_offset} + r.name_bytes > h.strings.bytes ||
        std::uint64_t{r.image_offset} + r.image_bytes > h.strings.bytes)
      return bad(fmt("object %u: name or image path lies outside the string table", i));
    if (r.id > INT32_MAX) return bad(fmt("object %u: id %u exceeds 2^31-1", i, r.id));
    if (r.first_descriptor != next_descriptor)
      return bad(fmt("counts do not add up: object %u starts at descriptor %u, expected %" PRIu64, i,
                     r.first_descriptor, next_descriptor));
    next_descriptor += r.descriptor_count;
    if (next_descriptor > n)
      return bad(fmt("counts do not add up: object %u ends at descriptor %" PRIu64 ", the file has %" PRIu64, i,
                     next_descriptor, n));
    if (r.width < 0 || r.height < 0 || !std::isfinite(r.distance_mm) || r.distance_mm < 0)
      return bad(fmt("object %u: invalid size %dx%d or distance %g", i, r.width, r.height,
                     static_cast<double>(r.distance_mm)));
    ObjectInfo info;
    info.id = r.id;
    info.name.assign(strings + r.name_offset, r.name_bytes);
    info.image_path.assign(strings + r.image_offset, r.image_bytes);
    info.width = r.width;
    info.height = r.height;
    info.first_descriptor = r.first_descriptor;
    info.descriptor_count = r.descriptor_count;
    info.distance_mm = r.distance_mm;
    db.objects_.push_back(std::move(info));
    db.id_index_.emplace_back(r.id, i);
  }
  if (next_descriptor != n)
    return bad(fmt("counts do not add up: objects hold %" PRIu64 " descriptors, the header says %" PRIu64,
                   next_descriptor, n));
  std::sort(db.id_index_.begin(), db.id_index_.end());
  for (std::size_t i = 1; i < db.id_index_.size(); ++i)
    if (db.id_index_[i].first == db.id_index_[i - 1].first)
      return bad(fmt("object id %u appears twice", db.id_index_[i].first));
  // Every descriptor's object id must name the object whose range holds it: the Searcher votes with these ids.
  for (const auto& o : db.objects_)
    for (std::uint32_t k = 0; k < o.descriptor_count; ++k)
      if (db.descriptor_objects_[o.first_descriptor + k] != o.id)
        return bad(fmt("descriptor %u belongs to object %u but is labelled %u", o.first_descriptor + k, o.id,
                       db.descriptor_objects_[o.first_descriptor + k]));
  return db;
}

Database::Database(Database&& other) noexcept { *this = std::move(other); }

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    release();
    path_ = std::move(other.path_);
    map_ = std::exchange(other.map_, nullptr);
    map_bytes_ = std::exchange(other.map_bytes_, 0);
    base_ = std::exchange(other.base_, nullptr);
    size_ = std::exchange(other.size_, 0);
    objects_ = std::move(other.objects_);
    id_index_ = std::move(other.id_index_);
    descriptor_count_ = std::exchange(other.descriptor_count_, 0);
    descriptors_ = std::exchange(other.descriptors_, nullptr);
    descriptor_objects_ = std::exchange(other.descriptor_objects_, nullptr);
    keypoints_ = std::exchange(other.keypoints_, nullptr);
    octave_mode_ = other.octave_mode_;
    reference_distance_mm_ = other.reference_distance_mm_;
    params_ = other.params_;
    version_ = other.version_;
    checksum_ = other.checksum_;
    created_unix_s_ = other.created_unix_s_;
  }
  return *this;
}

Database::~Database() { release(); }

void Database::release() noexcept {
  if (map_ != nullptr) ::munmap(map_, map_bytes_);
  map_ = nullptr;
}

std::int64_t Database::object_index(std::int32_t id) const noexcept {
  if (id < 0) return -1;
  auto it = std::lower_bound(id_index_.begin(), id_index_.end(), std::pair{static_cast<std::uint32_t>(id), 0u});
  if (it == id_index_.end() || it->first != static_cast<std::uint32_t>(id)) return -1;
  return it->second;
}

std::string_view Database::object_name(std::int32_t id) const noexcept {
  const auto i = object_index(id);
  return i < 0 ? std::string_view{} : std::string_view{objects_[static_cast<std::size_t>(i)].name};
}

}  // namespace rangesift::db
