#include "db/builder.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <ctime>
#include <limits>

#include "base/posix.hpp"
#include "db/checksum.hpp"
#include "db/format.hpp"

namespace rangesift::db {

DatabaseBuilder::DatabaseBuilder(OctaveMode mode, float reference_distance_mm, BuildParams params)
    : mode_(mode), reference_distance_mm_(reference_distance_mm), params_(params) {}

DatabaseBuilder DatabaseBuilder::from(const Database& db) {
  DatabaseBuilder b(db.octave_mode(), db.reference_distance_mm(), db.build_params());
  for (std::size_t i = 0; i < db.object_count(); ++i) {
    const ObjectInfo& o = db.object(i);
    NewObject n;
    n.name = o.name;
    n.image_path = o.image_path;
    n.width = o.width;
    n.height = o.height;
    n.distance_mm = o.distance_mm;
    const std::uint8_t* d = db.descriptors() + std::size_t{o.first_descriptor} * format::kDescriptorBytes;
    n.descriptors.assign(d, d + std::size_t{o.descriptor_count} * format::kDescriptorBytes);
    n.keypoints.assign(db.keypoints() + o.first_descriptor, db.keypoints() + o.first_descriptor + o.descriptor_count);
    b.objects_.emplace_back(o.id, std::move(n));
    b.next_id_ = std::max(b.next_id_, o.id + 1);
  }
  return b;
}

std::size_t DatabaseBuilder::descriptor_count() const noexcept {
  std::size_t n = 0;
  for (const auto& [id, o] : objects_) n += o.keypoints.size();
  return n;
}

Result<std::uint32_t> DatabaseBuilder::add(NewObject object) {
  if (object.name.empty()) return fail(Errc::invalid_argument, "object name is empty");
  if (object.descriptors.size() != object.keypoints.size() * format::kDescriptorBytes)
    return fail(Errc::invalid_argument, "object '" + object.name + "': " + std::to_string(object.descriptors.size()) +
                                            " descriptor bytes for " + std::to_string(object.keypoints.size()) +
                                            " keypoints");
  for (const auto& [id, o] : objects_)
    if (o.name == object.name) return fail(Errc::invalid_argument, "object '" + object.name + "' already exists");
  if (descriptor_count() + object.keypoints.size() > std::numeric_limits<std::uint32_t>::max())
    return fail(Errc::invalid_argument, "database would exceed 2^32-1 descriptors");
  if (next_id_ > static_cast<std::uint32_t>(std::numeric_limits<std::int32_t>::max()))
    return fail(Errc::exhausted, "object ids exhausted");
  const std::uint32_t id = next_id_++;
  objects_.emplace_back(id, std::move(object));
  return id;
}

bool DatabaseBuilder::remove(std::uint32_t id) {
  auto it = std::find_if(objects_.begin(), objects_.end(), [id](const auto& p) { return p.first == id; });
  if (it == objects_.end()) return false;
  objects_.erase(it);
  return true;
}

namespace {
std::uint64_t align_up(std::uint64_t v, std::uint64_t a) { return (v + a - 1) / a * a; }
}  // namespace

Result<std::vector<std::uint8_t>> DatabaseBuilder::serialize() const {
  format::FileHeader h{};
  std::memcpy(h.magic, format::kMagic, sizeof h.magic);
  h.version = format::kVersion;
  h.header_bytes = sizeof h;
  h.descriptor_kind = format::kDescriptorKindSift128U8;
  h.descriptor_bytes = format::kDescriptorBytes;
  h.octave_mode = static_cast<std::uint8_t>(mode_);
  h.reference_distance_mm = reference_distance_mm_;
  h.object_count = static_cast<std::uint32_t>(objects_.size());
  h.descriptor_count = descriptor_count();
  h.created_unix_s = static_cast<std::uint64_t>(std::time(nullptr));
  h.params = params_;

  std::string strings;
  std::vector<format::ObjectRecord> records;
  records.reserve(objects_.size());
  std::uint32_t first = 0;
  for (const auto& [id, o] : objects_) {
    format::ObjectRecord r{};
    r.id = id;
    r.name_offset = static_cast<std::uint32_t>(strings.size());
    r.name_bytes = static_cast<std::uint32_t>(o.name.size());
    strings += o.name;
    r.image_offset = static_cast<std::uint32_t>(strings.size());
    r.image_bytes = static_cast<std::uint32_t>(o.image_path.size());
    strings += o.image_path;
    r.width = o.width;
    r.height = o.height;
    r.distance_mm = o.distance_mm;
    r.first_descriptor = first;
    r.descriptor_count = static_cast<std::uint32_t>(o.keypoints.size());
    first += r.descriptor_count;
    records.push_back(r);
  }
  if (strings.size() > std::numeric_limits<std::uint32_t>::max())
    return fail(Errc::invalid_argument, "names and paths exceed 4 GiB");

  const std::uint64_t n = h.descriptor_count;
  h.objects = {sizeof h, records.size() * sizeof(format::ObjectRecord)};
  h.strings = {h.objects.offset + h.objects.bytes, strings.size()};
  h.descriptors = {align_up(h.strings.offset + h.strings.bytes, format::kDescriptorAlign),
                   n * format::kDescriptorBytes};
  h.descriptor_objects = {h.descriptors.offset + h.descriptors.bytes, n * 4};
  h.keypoints = {h.descriptor_objects.offset + h.descriptor_objects.bytes, n * sizeof(format::KeypointRecord)};
  h.file_bytes = h.keypoints.offset + h.keypoints.bytes;

  std::vector<std::uint8_t> out(h.file_bytes, 0);
  std::memcpy(out.data() + h.objects.offset, records.data(), h.objects.bytes);
  std::memcpy(out.data() + h.strings.offset, strings.data(), strings.size());
  std::uint8_t* desc = out.data() + h.descriptors.offset;
  std::uint8_t* ids = out.data() + h.descriptor_objects.offset;
  std::uint8_t* kps = out.data() + h.keypoints.offset;
  for (const auto& [id, o] : objects_) {
    std::memcpy(desc, o.descriptors.data(), o.descriptors.size());
    desc += o.descriptors.size();
    for (std::size_t k = 0; k < o.keypoints.size(); ++k, ids += 4) std::memcpy(ids, &id, 4);
    std::memcpy(kps, o.keypoints.data(), o.keypoints.size() * sizeof(format::KeypointRecord));
    kps += o.keypoints.size() * sizeof(format::KeypointRecord);
  }
  std::memcpy(out.data(), &h, sizeof h);
  h.checksum = file_checksum(out.data(), out.size());
  std::memcpy(out.data() + format::kChecksumOffset, &h.checksum, sizeof h.checksum);
  return out;
}

Status DatabaseBuilder::write(const std::string& path, const WriteOptions& options) const {
  auto bytes = serialize();
  if (!bytes) return std::unexpected(bytes.error().context(path));
  return write_file_atomically(path, *bytes, options);
}

Status write_file_atomically(const std::string& path, std::span<const std::uint8_t> bytes,
                             const WriteOptions& options) {
  const auto slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  std::string tmp = path + ".tmp.XXXXXX";
  auto fd = posix_call("mkstemp(" + tmp + ")", [&] { return ::mkstemp(tmp.data()); });
  if (!fd) return std::unexpected(fd.error());
  auto abandon = [&](Error e) {
    ::close(*fd);
    ::unlink(tmp.c_str());
    return std::unexpected(std::move(e));
  };
  std::size_t done = 0;
  while (done < bytes.size()) {
    auto w = posix_call("write(" + tmp + ")", [&] { return ::write(*fd, bytes.data() + done, bytes.size() - done); });
    if (!w) return abandon(w.error());
    done += static_cast<std::size_t>(*w);
  }
  if (::fchmod(*fd, 0644) != 0) return abandon(Error(Errc::io, "fchmod(" + tmp + ")", errno));
  if (auto s = posix_call("fsync(" + tmp + ")", [&] { return ::fsync(*fd); }); !s) return abandon(s.error());
  if (::close(*fd) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    return fail(Errc::io, "close(" + tmp + ")", e);
  }
  if (options.before_rename) options.before_rename();
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    return fail(Errc::io, "rename(" + tmp + ", " + path + ")", e);
  }
  // The rename is durable only once the directory entry is on disk.
  auto dfd = posix_call("open(" + dir + ")", [&] { return ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); });
  if (!dfd) return std::unexpected(dfd.error());
  auto synced = posix_call("fsync(" + dir + ")", [&] { return ::fsync(*dfd); });
  ::close(*dfd);
  if (!synced) return std::unexpected(synced.error());
  return {};
}

}  // namespace rangesift::db
