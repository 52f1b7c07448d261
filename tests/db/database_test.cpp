// Object database: round-trip, atomic replacement under a crash, and refusal of every kind of bad file.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "db/builder.hpp"
#include "db/checksum.hpp"
#include "db/database.hpp"
#include "db/format.hpp"

namespace rangesift::db {
namespace {

namespace fs = std::filesystem;

NewObject random_object(const std::string& name, std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  NewObject o;
  o.name = name;
  o.image_path = "images/" + name + ".png";
  o.width = 640;
  o.height = 480;
  o.distance_mm = 2000;
  o.descriptors.resize(n * 128);
  for (auto& b : o.descriptors) b = static_cast<std::uint8_t>(rng());
  for (std::size_t i = 0; i < n; ++i)
    o.keypoints.push_back({float(i), float(2 * i), 1.5f + float(i % 7), 0.25f * float(i % 11)});
  return o;
}

class DbTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rsdb_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  DatabaseBuilder sample() const {
    DatabaseBuilder b(OctaveMode::single, 3000.f, BuildParams{-1, 1, 3, 1.6f, 0.04f, 10.f, {}});
    EXPECT_TRUE(b.add(random_object("ace", 37, 1)));
    EXPECT_TRUE(b.add(random_object("boat", 0, 2)));  // an object without descriptors is legal
    EXPECT_TRUE(b.add(random_object("graf", 101, 3)));
    return b;
  }

  static std::vector<std::uint8_t> read_all(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  static void write_all(const std::string& path, const std::vector<std::uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  // Rewrites the checksum so a test reaches the structural check it targets.
  static void reseal(std::vector<std::uint8_t>& bytes) {
    const std::uint64_t sum = file_checksum(bytes.data(), bytes.size());
    std::memcpy(bytes.data() + format::kChecksumOffset, &sum, 8);
  }
  static format::FileHeader header(const std::vector<std::uint8_t>& bytes) {
    format::FileHeader h;
    std::memcpy(&h, bytes.data(), sizeof h);
    return h;
  }
  static void put_header(std::vector<std::uint8_t>& bytes, const format::FileHeader& h) {
    std::memcpy(bytes.data(), &h, sizeof h);
  }

  std::string expect_refused(const std::vector<std::uint8_t>& bytes, const std::string& needle) {
    const std::string path = file("bad.rsdb");
    write_all(path, bytes);
    auto db = Database::open(path);
    EXPECT_FALSE(db.has_value()) << "expected refusal containing '" << needle << "'";
    if (db) return {};
    const std::string msg = db.error().message();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    return msg;
  }

  fs::path dir_;
};

TEST(Checksum, MatchesXxh64ReferenceVectors) {
  // Published XXH64 test values (seed 0).
  EXPECT_EQ(xxh64("", 0), 0xEF46DB3751D8E999ULL);
  EXPECT_EQ(xxh64("a", 1), 0xD24EC4F1A98C6E5BULL);
  EXPECT_EQ(xxh64("abc", 3), 0x44BC2CF5AD770999ULL);
  const char* fox = "Nobody inspects the spammish repetition";
  EXPECT_EQ(xxh64(fox, std::strlen(fox)), 0xFBCEA83C8A378BF1ULL);
}

TEST_F(DbTest, RoundTripKeepsEveryField) {
  const DatabaseBuilder b = sample();
  ASSERT_TRUE(b.write(file("objects.rsdb")));
  auto db = Database::open(file("objects.rsdb"));
  ASSERT_TRUE(db) << db.error().message();
  EXPECT_EQ(db->object_count(), 3u);
  EXPECT_EQ(db->descriptor_count(), 138u);
  EXPECT_EQ(db->octave_mode(), OctaveMode::single);
  EXPECT_FLOAT_EQ(db->reference_distance_mm(), 3000.f);
  EXPECT_EQ(db->build_params().first_octave, -1);
  EXPECT_EQ(db->build_params().octaves, 1);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(db->descriptors()) % 64, 0u);
  std::size_t at = 0;
  for (std::size_t i = 0; i < db->object_count(); ++i) {
    const auto& [id, src] = b.objects()[i];
    const ObjectInfo& o = db->object(i);
    EXPECT_EQ(o.id, id);
    EXPECT_EQ(o.name, src.name);
    EXPECT_EQ(o.image_path, src.image_path);
    EXPECT_EQ(o.width, 640);
    EXPECT_EQ(o.first_descriptor, at);
    EXPECT_EQ(o.descriptor_count, src.keypoints.size());
    EXPECT_EQ(std::memcmp(db->descriptors() + at * 128, src.descriptors.data(), src.descriptors.size()), 0);
    for (std::size_t k = 0; k < src.keypoints.size(); ++k) {
      EXPECT_EQ(db->descriptor_objects()[at + k], id);
      EXPECT_EQ(db->keypoints()[at + k].sigma, src.keypoints[k].sigma);
    }
    EXPECT_EQ(db->object_name(static_cast<std::int32_t>(id)), src.name);
    at += o.descriptor_count;
  }
  EXPECT_EQ(db->object_name(999), "");
  EXPECT_EQ(db->object_name(-1), "");
}

TEST_F(DbTest, AddAndRemoveThroughBuilderKeepIdsStable) {
  ASSERT_TRUE(sample().write(file("objects.rsdb")));
  auto db = Database::open(file("objects.rsdb"));
  ASSERT_TRUE(db);
  DatabaseBuilder b = DatabaseBuilder::from(*db);
  EXPECT_TRUE(b.remove(1));
  EXPECT_FALSE(b.remove(1));
  auto id = b.add(random_object("wall", 5, 9));
  ASSERT_TRUE(id);
  EXPECT_EQ(*id, 3u);  // never reuses an id
  EXPECT_FALSE(b.add(random_object("ace", 5, 9)));  // duplicate name
  ASSERT_TRUE(b.write(file("objects.rsdb")));
  auto again = Database::open(file("objects.rsdb"));
  ASSERT_TRUE(again) << again.error().message();
  EXPECT_EQ(again->object_count(), 3u);
  EXPECT_EQ(again->descriptor_count(), 37u + 101u + 5u);
  EXPECT_EQ(again->object_name(3), "wall");
  EXPECT_EQ(again->object_name(1), "");
}

TEST_F(DbTest, CrashBetweenWriteAndRenameLeavesOldFileIntact) {
  const std::string path = file("objects.rsdb");
  ASSERT_TRUE(sample().write(path));
  const auto before = read_all(path);

  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    DatabaseBuilder b(OctaveMode::multi, 0.f);
    (void)b.add(random_object("other", 500, 7));
    WriteOptions w;
    w.before_rename = [&] {
      const char c = 'x';
      (void)!::write(ready[1], &c, 1);
      ::pause();  // the parent kills us here
    };
    (void)b.write(path, w);
    ::_exit(0);
  }
  char c;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ::close(ready[0]);
  ::close(ready[1]);
  ASSERT_TRUE(WIFSIGNALED(status));

  EXPECT_EQ(read_all(path), before);
  auto db = Database::open(path);
  ASSERT_TRUE(db) << db.error().message();
  EXPECT_EQ(db->object_count(), 3u);
  EXPECT_EQ(db->object_name(0), "ace");
}

TEST_F(DbTest, FailedWriteLeavesNoTemporaryAndOldFile) {
  const std::string path = file("objects.rsdb");
  ASSERT_TRUE(sample().write(path));
  auto s = sample().write(file("no/such/dir/objects.rsdb"));
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("no/such/dir"), std::string::npos) << s.error().message();
  std::size_t files = 0;
  for (auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
}

TEST_F(DbTest, RefusesTruncatedFile) {
  auto bytes = *sample().serialize();
  bytes.resize(bytes.size() - 10);
  expect_refused(bytes, "truncated");
  bytes.resize(100);
  expect_refused(bytes, "truncated");
  expect_refused({}, "truncated");
}

TEST_F(DbTest, RefusesWrongMagic) {
  auto bytes = *sample().serialize();
  bytes[0] = 'X';
  expect_refused(bytes, "wrong magic");
}

TEST_F(DbTest, RefusesNewerVersion) {
  auto bytes = *sample().serialize();
  auto h = header(bytes);
  h.version = format::kVersion + 1;
  put_header(bytes, h);
  reseal(bytes);
  expect_refused(bytes, "newer than this build supports");
}

TEST_F(DbTest, RefusesChecksumMismatch) {
  auto bytes = *sample().serialize();
  bytes[bytes.size() - 1] ^= 0x40;  // one bit in the last keypoint
  expect_refused(bytes, "checksum mismatch");
  auto db = Database::view(bytes.data(), bytes.size(), "mem", OpenOptions{.verify_checksum = false});
  EXPECT_TRUE(db) << "structure is fine; only the checksum is wrong";
}

TEST_F(DbTest, RefusesCountsThatDoNotAddUp) {
  const auto good = *sample().serialize();
  {
    auto bytes = good;
    auto h = header(bytes);
    h.descriptor_count += 1;
    put_header(bytes, h);
    reseal(bytes);
    expect_refused(bytes, "counts do not add up");
  }
  {
    auto bytes = good;
    auto h = header(bytes);
    h.object_count += 1;
    put_header(bytes, h);
    reseal(bytes);
    expect_refused(bytes, "counts do not add up");
  }
  {  // an object claims more descriptors than it has
    auto bytes = good;
    auto h = header(bytes);
    format::ObjectRecord r;
    std::memcpy(&r, bytes.data() + h.objects.offset, sizeof r);
    r.descriptor_count += 1;
    std::memcpy(bytes.data() + h.objects.offset, &r, sizeof r);
    reseal(bytes);
    expect_refused(bytes, "counts do not add up");
  }
  {  // a descriptor labelled with the wrong object
    auto bytes = good;
    auto h = header(bytes);
    bytes[h.descriptor_objects.offset] = 2;
    reseal(bytes);
    expect_refused(bytes, "is labelled");
  }
  {  // a section pointing beyond the end
    auto bytes = good;
    auto h = header(bytes);
    h.keypoints.offset = h.file_bytes;
    put_header(bytes, h);
    reseal(bytes);
    expect_refused(bytes, "outside the file");
  }
}

TEST_F(DbTest, RefusesMissingFileWithItsName) {
  auto db = Database::open(file("absent.rsdb"));
  ASSERT_FALSE(db);
  EXPECT_NE(db.error().message().find("absent.rsdb"), std::string::npos);
  EXPECT_NE(db.error().message().find("No such file"), std::string::npos);
}

// Every single-byte change of the header must be either refused or harmless (never a crash).
TEST_F(DbTest, EveryHeaderByteFlipIsRefusedOrValid) {
  const auto good = *sample().serialize();
  for (std::size_t i = 0; i < sizeof(format::FileHeader); ++i) {
    auto bytes = good;
    bytes[i] ^= 0xA5;
    auto db = Database::view(bytes.data(), bytes.size(), "mem");
    if (i < format::kChecksumOffset || i >= format::kChecksumOffset + 8) {
      EXPECT_FALSE(db) << "byte " << i;
    }
  }
}

}  // namespace
}  // namespace rangesift::db
