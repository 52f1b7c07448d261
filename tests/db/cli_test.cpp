// `rangesift db ...` and `rangesift match` end to end with the product SIFT: build a database from a TOML manifest
// of real images, recognise the Ace cover in clutter and boat/graf views, and the error paths users hit.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

namespace {

namespace fs = std::filesystem;
const std::string kData = RANGESIFT_DATA_DIR;

struct CliRun {
  int status;
  std::string out;
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(RANGESIFT_CLI) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (p != nullptr && std::fgets(buf.data(), buf.size(), p) != nullptr) out += buf.data();
  const int st = p != nullptr ? ::pclose(p) : -1;
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

class Cli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<fs::path>(fs::temp_directory_path() / ("rangesift_cli_" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    std::ofstream m(*dir_ / "objects.toml");
    m << "[[object]]\nname = \"ace\"\nimage = \"" << kData << "/recognition_pairs/stanford_mvs_ace/Ace_0.png\"\n"
      << "[[object]]\nname = \"boat\"\nimage = \"" << kData << "/oxford_affine/boat/img1.png\"\n"
      << "[[object]]\nname = \"graf\"\nimage = \"" << kData << "/oxford_affine/graf/img1.png\"\n"
      << "[[object]]\nname = \"wall\"\nimage = \"" << kData
      << "/oxford_affine/wall/img1.png\"\ncrop = [0, 0, 500, 400]\n";
    m.close();
    build_ =
        std::make_unique<CliRun>(run("db build --manifest " + (*dir_ / "objects.toml").string() + " --out " + db()));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    dir_.reset();
    build_.reset();
  }
  static std::string db() { return (*dir_ / "objects.rsdb").string(); }
  static inline std::unique_ptr<fs::path> dir_;
  static inline std::unique_ptr<CliRun> build_;
};

TEST_F(Cli, BuildListInspectVerify) {
  ASSERT_EQ(build_->status, 0) << build_->out;
  EXPECT_NE(build_->out.find("4 objects"), std::string::npos) << build_->out;
  EXPECT_NE(build_->out.find("db: 4/4 wall"), std::string::npos) << "plain progress lines when not a TTY";
  auto list = run("db list " + db());
  EXPECT_EQ(list.status, 0);
  for (const char* name : {"ace", "boat", "graf", "wall"})
    EXPECT_NE(list.out.find(name), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("500x400"), std::string::npos) << "crop applied: " << list.out;
  auto inspect = run("db inspect " + db());
  EXPECT_EQ(inspect.status, 0);
  EXPECT_NE(inspect.out.find("octave mode:        multi"), std::string::npos) << inspect.out;
  auto verify = run("db verify " + db());
  EXPECT_EQ(verify.status, 0) << verify.out;
  EXPECT_NE(verify.out.find("OK"), std::string::npos);
}

TEST_F(Cli, MatchRecognisesRealObjects) {
  ASSERT_EQ(build_->status, 0) << build_->out;
  auto ace = run("match --db " + db() + " --json " + kData + "/recognition_pairs/stanford_mvs_ace/Ace_1.png");
  ASSERT_EQ(ace.status, 0) << ace.out;
  EXPECT_NE(ace.out.find("\"object\":\"ace\""), std::string::npos) << ace.out;
  for (const char* q : {"boat/img2.png", "boat/img3.png", "graf/img2.png", "graf/img3.png"}) {
    auto r = run("match --db " + db() + " --cutoff 150 " + kData + "/oxford_affine/" + q);
    ASSERT_EQ(r.status, 0) << r.out;
    const std::string want = std::string(q).substr(0, 4);
    EXPECT_NE(r.out.find(": " + want + " (id"), std::string::npos) << q << ": " << r.out;
  }
}

TEST_F(Cli, RemoveThenListAndCorruptionIsReported) {
  ASSERT_EQ(build_->status, 0) << build_->out;
  const std::string copy = (*dir_ / "copy.rsdb").string();
  fs::copy_file(db(), copy, fs::copy_options::overwrite_existing);
  auto rm = run("db remove " + copy + " --name wall");
  EXPECT_EQ(rm.status, 0) << rm.out;
  EXPECT_EQ(run("db list " + copy).out.find("wall"), std::string::npos);
  auto missing = run("db remove " + copy + " --name nosuch");
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.out.find("no object named 'nosuch'"), std::string::npos) << missing.out;
  {
    std::fstream f(copy, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-5, std::ios::end);
    f.put('\x7f');
  }
  auto verify = run("db verify " + copy);
  EXPECT_NE(verify.status, 0);
  EXPECT_NE(verify.out.find(copy + ": checksum mismatch"), std::string::npos) << verify.out;
}

TEST_F(Cli, ManifestErrorsNameFileLineAndField) {
  const std::string bad = (*dir_ / "bad.toml").string();
  std::ofstream(bad) << "[[object]]\nname = \"x\"\n\n[[object]]\nname = \"y\"\nimage = \"y.png\"\ncrop = [1, 2]\n";
  auto r = run("db build --manifest " + bad + " --out " + (*dir_ / "bad.rsdb").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("bad.toml:1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'image'"), std::string::npos) << r.out;
  std::ofstream(bad) << "[[object]]\nname = \"y\"\nimage = \"y.png\"\ncrop = [1, 2]\n";
  r = run("db build --manifest " + bad + " --out " + (*dir_ / "bad.rsdb").string());
  EXPECT_NE(r.out.find("bad.toml:4"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("crop must be"), std::string::npos) << r.out;
  auto nofile = run("match --db " + (*dir_ / "absent.rsdb").string() + " x.png");
  EXPECT_NE(nofile.status, 0);
  EXPECT_NE(nofile.out.find("absent.rsdb"), std::string::npos) << nofile.out;
  EXPECT_FALSE(fs::exists(*dir_ / "bad.rsdb"));
}

// The thesis' setup (sections 9.2, 10.1): one database per reference distance 2, 3, 4, 5 m, each in multi- and
// single-octave mode, built by `rangesift db build` from photographs taken at a known distance (here: 1.5 m), each
// image rescaled to the reference distance by similar triangles. A view of the object taken at the same 1.5 m is
// rescaled the same way by `match --distance-mm` and must be recognised by every database.
TEST_F(Cli, ThesisSetupDatabasesAt2To5MetresMultiAndSingleOctave) {
  const fs::path manifest = *dir_ / "thesis.toml";
  {
    std::ofstream m(manifest);
    m << "[[object]]\nname = \"boat\"\nimage = \"" << kData << "/oxford_affine/boat/img1.png\"\ndistance_mm = 1500\n"
      << "[[object]]\nname = \"graf\"\nimage = \"" << kData << "/oxford_affine/graf/img1.png\"\ndistance_mm = 1500\n"
      << "[[object]]\nname = \"ace\"\nimage = \"" << kData
      << "/recognition_pairs/stanford_mvs_ace/Ace_0.png\"\ndistance_mm = 1500\n";
  }
  struct Query {
    const char* path;
    const char* object;
  };
  const Query queries[] = {{"/oxford_affine/boat/img2.png", "boat"},
                           {"/recognition_pairs/stanford_mvs_ace/Ace_1.png", "ace"}};
  for (const char* octaves : {"all", "1"}) {
    const bool single = std::string(octaves) == "1";
    long previous_descriptors = -1;
    for (int d : {2000, 3000, 4000, 5000}) {
      SCOPED_TRACE(std::string("octaves ") + octaves + ", " + std::to_string(d) + " mm");
      const std::string out = (*dir_ / ("thesis_" + std::to_string(d) + "_" + octaves + ".rsdb")).string();
      auto b = run("db build --manifest " + manifest.string() + " --out " + out + " --octaves " + octaves +
                   " --ref-distance " + std::to_string(d));
      ASSERT_EQ(b.status, 0) << b.out;
      auto inspect = run("db inspect " + out);
      ASSERT_EQ(inspect.status, 0) << inspect.out;
      EXPECT_NE(inspect.out.find("reference distance: " + std::to_string(d) + " mm"), std::string::npos) << inspect.out;
      EXPECT_NE(inspect.out.find(single ? "octave mode:        single" : "octave mode:        multi"),
                std::string::npos)
          << inspect.out;
      // boat img1 is 850x680; seen from d instead of 1.5 m it shrinks by 1500/d (rounded).
      const int w = static_cast<int>(850.0 * 1500 / d + 0.5), h = static_cast<int>(680.0 * 1500 / d + 0.5);
      auto list = run("db list " + out);
      EXPECT_NE(list.out.find(std::to_string(w) + "x" + std::to_string(h)), std::string::npos) << list.out;
      // Fewer pixels, fewer descriptors: the database shrinks monotonically with the reference distance.
      const auto at = inspect.out.find("descriptors:");
      ASSERT_NE(at, std::string::npos) << inspect.out;
      const long descriptors = std::stol(inspect.out.substr(at + 12));
      if (previous_descriptors >= 0) {
        EXPECT_LT(descriptors, previous_descriptors);
      }
      previous_descriptors = descriptors;
      for (const Query& q : queries) {
        auto r = run("match --db " + out + " --cutoff 150 --distance-mm 1500 --json " + kData + q.path);
        ASSERT_EQ(r.status, 0) << r.out;
        EXPECT_NE(r.out.find(std::string("\"object\":\"") + q.object + "\""), std::string::npos) << q.path << r.out;
      }
    }
  }
}

}  // namespace
