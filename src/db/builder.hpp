#pragma once
// Assembles an object database in memory and writes it atomically: temporary file in the target's directory,
// fsync, rename, fsync of the directory. A crash or a full disk at any point leaves the previous file intact.
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "base/error.hpp"
#include "db/database.hpp"

namespace rangesift::db {

struct NewObject {
  std::string name;
  std::string image_path;
  std::int32_t width = 0;
  std::int32_t height = 0;
  float distance_mm = 0;
  std::vector<std::uint8_t> descriptors;  // n * 128
  std::vector<KeypointRecord> keypoints;  // n
};

struct WriteOptions {
  // Test hook: runs after the temporary file is complete and synced, before the rename.
  std::function<void()> before_rename;
};

class DatabaseBuilder {
 public:
  DatabaseBuilder() = default;
  DatabaseBuilder(OctaveMode mode, float reference_distance_mm, BuildParams params = {});
  // Copies every object of an existing database (for `db add` / `db remove`).
  static DatabaseBuilder from(const Database& db);

  // Returns the new object's id (ids are never reused within one file lineage: max id + 1).
  Result<std::uint32_t> add(NewObject object);
  // Removes by id; false if there is no such object.
  bool remove(std::uint32_t id);

  [[nodiscard]] std::size_t object_count() const noexcept { return objects_.size(); }
  [[nodiscard]] std::size_t descriptor_count() const noexcept;
  [[nodiscard]] const std::vector<std::pair<std::uint32_t, NewObject>>& objects() const noexcept { return objects_; }
  [[nodiscard]] OctaveMode octave_mode() const noexcept { return mode_; }
  [[nodiscard]] float reference_distance_mm() const noexcept { return reference_distance_mm_; }
  [[nodiscard]] const BuildParams& params() const noexcept { return params_; }

  // The complete file image (header, tables, checksum).
  [[nodiscard]] Result<std::vector<std::uint8_t>> serialize() const;
  Status write(const std::string& path, const WriteOptions& options = {}) const;

 private:
  OctaveMode mode_ = OctaveMode::multi;
  float reference_distance_mm_ = 0;
  BuildParams params_{};
  std::uint32_t next_id_ = 0;
  std::vector<std::pair<std::uint32_t, NewObject>> objects_;
};

// Writes `bytes` to `path` atomically (see above). Exposed for tools that produce a file image themselves.
Status write_file_atomically(const std::string& path, std::span<const std::uint8_t> bytes,
                             const WriteOptions& options = {});

}  // namespace rangesift::db
