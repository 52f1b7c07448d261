#pragma once
// A read-only, mmap'ed object database (`.rsdb`, see format.hpp). open() validates every count, offset and the
// checksum before anything is handed out, so a bad file is an Error naming the file and the problem, never a crash.
// The descriptors are used in place: loading a 1 M-descriptor file costs no copy.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "base/error.hpp"
#include "db/format.hpp"

namespace rangesift::db {

enum class OctaveMode : std::uint8_t { multi, single };

std::string_view to_string(OctaveMode mode) noexcept;

struct ObjectInfo {
  std::uint32_t id = 0;
  std::string name;
  std::string image_path;
  std::int32_t width = 0;
  std::int32_t height = 0;
  std::uint32_t first_descriptor = 0;
  std::uint32_t descriptor_count = 0;
  float distance_mm = 0;  // distance the reference image was taken at; 0 = unknown
};

using KeypointRecord = format::KeypointRecord;
using BuildParams = format::BuildParams;

struct OpenOptions {
  bool verify_checksum = true;  // reading 150 MB costs ~20 ms; off only for tools that report it themselves
};

class Database {
 public:
  static Result<Database> open(const std::string& path, OpenOptions options = {});
  // Validates a file image already in memory (the fuzzer and tests); `name` is used in messages.
  // The bytes must outlive the Database.
  static Result<Database> view(const std::uint8_t* bytes, std::size_t size, std::string name,
                               OpenOptions options = {});

  Database() = default;  // empty: no objects, no descriptors
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  [[nodiscard]] std::size_t object_count() const noexcept { return objects_.size(); }
  [[nodiscard]] const ObjectInfo& object(std::size_t i) const { return objects_[i]; }
  // Index in [0, object_count()) of the object with this id, or -1.
  [[nodiscard]] std::int64_t object_index(std::int32_t id) const noexcept;
  [[nodiscard]] std::string_view object_name(std::int32_t id) const noexcept;  // "" if unknown

  [[nodiscard]] std::size_t descriptor_count() const noexcept { return descriptor_count_; }
  [[nodiscard]] const std::uint8_t* descriptors() const noexcept { return descriptors_; }  // 64-byte aligned, n*128
  [[nodiscard]] const std::uint32_t* descriptor_objects() const noexcept { return descriptor_objects_; }  // ids
  [[nodiscard]] const KeypointRecord* keypoints() const noexcept { return keypoints_; }

  [[nodiscard]] OctaveMode octave_mode() const noexcept { return octave_mode_; }
  [[nodiscard]] float reference_distance_mm() const noexcept { return reference_distance_mm_; }
  [[nodiscard]] const BuildParams& build_params() const noexcept { return params_; }
  [[nodiscard]] std::uint32_t format_version() const noexcept { return version_; }
  [[nodiscard]] std::uint64_t checksum() const noexcept { return checksum_; }
  [[nodiscard]] std::uint64_t file_bytes() const noexcept { return size_; }
  [[nodiscard]] std::uint64_t created_unix_s() const noexcept { return created_unix_s_; }

 private:
  static Result<Database> parse(const std::uint8_t* bytes, std::size_t size, std::string name, OpenOptions options);
  void release() noexcept;

  std::string path_;
  void* map_ = nullptr;  // owned mapping (nullptr for view())
  std::size_t map_bytes_ = 0;
  const std::uint8_t* base_ = nullptr;
  std::size_t size_ = 0;
  std::vector<ObjectInfo> objects_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> id_index_;  // (id, index), sorted by id
  std::size_t descriptor_count_ = 0;
  const std::uint8_t* descriptors_ = nullptr;
  const std::uint32_t* descriptor_objects_ = nullptr;
  const KeypointRecord* keypoints_ = nullptr;
  OctaveMode octave_mode_ = OctaveMode::multi;
  float reference_distance_mm_ = 0;
  BuildParams params_{};
  std::uint32_t version_ = 0;
  std::uint64_t checksum_ = 0;
  std::uint64_t created_unix_s_ = 0;
};

}  // namespace rangesift::db
