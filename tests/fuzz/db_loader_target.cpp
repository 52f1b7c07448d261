#include "db_loader_target.hpp"

#include <cstring>
#include <vector>

#include "db/database.hpp"

namespace rangesift::fuzz {

bool load_database(const std::uint8_t* data, std::size_t size) {
  // Like a mapped file: 64-byte aligned.
  std::vector<std::uint8_t> storage(size + 64);
  std::uint8_t* p = storage.data() + (64 - reinterpret_cast<std::uintptr_t>(storage.data()) % 64) % 64;
  if (size != 0) std::memcpy(p, data, size);
  bool accepted = false;
  for (bool checksum : {false, true}) {
    auto db = db::Database::view(p, size, "fuzz-input", db::OpenOptions{.verify_checksum = checksum});
    if (!db) {
      if (db.error().message().empty()) __builtin_trap();  // a refusal must say why
      continue;
    }
    accepted = checksum;  // what Database::open would say
    std::uint64_t sink = 0;
    for (std::size_t i = 0; i < db->object_count(); ++i) {
      const auto& o = db->object(i);
      sink += o.name.size() + o.image_path.size() + db->object_name(static_cast<std::int32_t>(o.id)).size();
    }
    for (std::size_t i = 0; i < db->descriptor_count(); ++i) {
      sink += db->descriptors()[i * 128] + db->descriptors()[i * 128 + 127] + db->descriptor_objects()[i];
      sink += static_cast<std::uint64_t>(db->keypoints()[i].angle != 0.f);
    }
    volatile std::uint64_t keep = sink;
    (void)keep;
  }
  return accepted;
}

}  // namespace rangesift::fuzz
