#include "config/config.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace rangesift::config {
namespace {

const char* kMinimal = R"(
[[camera]]
name = "c"
role = "colour"
driver = "v4l2"
device = "/dev/video0"
[[camera]]
name = "r"
role = "range"
driver = "aravis"
[search]
database = "objects.rsdb"
)";

Result<Config> load(const std::string& text, std::vector<std::string> env = {}) {
  std::vector<char*> e;
  for (auto& s : env) e.push_back(s.data());
  e.push_back(nullptr);
  return load_text(text, "test.toml", "/etc/rs", e.data());
}

TEST(Config, DefaultsAndResolvedPaths) {
  auto c = load(kMinimal);
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_EQ(c->segment.bins, 9);
  EXPECT_EQ(c->search.cutoff, 100);
  EXPECT_EQ(c->search.database, "/etc/rs/objects.rsdb");
  ASSERT_EQ(c->cameras.size(), 2u);
  EXPECT_EQ(c->cameras[1].settings.format, PixelFormat::range_u16);
  EXPECT_EQ(c->threads.sift_workers, 2);
}

TEST(Config, OutOfRangeNamesFileLineKeyValueAndRange) {
  auto c = load(std::string(kMinimal) + "[segment]\nbins = 0\n");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message().find("test.toml:14:8: segment.bins: 0: out of range (allowed 1..256)"),
            std::string::npos)
      << c.error().message();
}

TEST(Config, UnknownKeyWrongTypeAndEveryErrorReported) {
  auto c = load(std::string(kMinimal) + "[segment]\nbinz = 3\nmin_area_px = \"many\"\n[bogus]\n");
  ASSERT_FALSE(c);
  const std::string m = c.error().message();
  EXPECT_NE(m.find("segment.binz: unknown key"), std::string::npos) << m;
  EXPECT_NE(m.find("segment.min_area_px: \"many\": expected an integer"), std::string::npos) << m;
  EXPECT_NE(m.find("bogus: unknown key"), std::string::npos) << m;
}

TEST(Config, NeedsOneColourAndOneRangeCamera) {
  auto c = load("[search]\ndatabase = \"x\"\n");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message().find("need exactly one colour and one range camera"), std::string::npos);
}

TEST(Config, EnvironmentOverridesSingleKeys) {
  auto c = load(kMinimal, {"RANGESIFT__SEGMENT__BINS=12", "RANGESIFT__THREADS__SIFT__PRIORITY=20",
                           "RANGESIFT__CAMERA__0__FPS=15", "RANGESIFT__SEARCH__DATABASE=/data/x.rsdb", "OTHER=1"});
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_EQ(c->segment.bins, 12);
  EXPECT_EQ(c->threads.sift.priority, 20);
  EXPECT_EQ(c->cameras[0].settings.fps, 15);
  EXPECT_EQ(c->search.database, "/data/x.rsdb");
}

TEST(Config, EnvironmentOverrideIsValidatedAndNamed) {
  auto c = load(kMinimal, {"RANGESIFT__SEGMENT__BINS=0"});
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message().find("RANGESIFT__SEGMENT__BINS=0 (environment): segment.bins: 0: out of range"),
            std::string::npos)
      << c.error().message();
  auto d = load(kMinimal, {"RANGESIFT__CAMERA__5__FPS=1"});
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().message().find("no such element"), std::string::npos) << d.error().message();
}

TEST(Config, SyntaxErrorHasLineAndColumn) {
  auto c = load("[segment\n");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message().find("test.toml:1:"), std::string::npos) << c.error().message();
}

TEST(Config, ThreadTable) {
  auto c = load(
      std::string(kMinimal) +
      "[threads]\nsift = { cpu = [0, 1], priority = 30, queue_depth = 8, queue_kind = \"freshest\", workers = 3 }\n"
      "capture = { cpu = 1, spin_us = 250 }\n");
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_EQ(c->threads.capture.spin_us, 250);
  EXPECT_EQ(c->threads.sift.spin_us, 0);  // default: sleep on the futex
  EXPECT_EQ(c->threads.sift.cpus, (std::vector<int>{0, 1}));
  EXPECT_EQ(c->threads.sift.priority, 30);
  EXPECT_EQ(c->threads.sift.queue_kind, QueueKind::freshest);
  EXPECT_EQ(c->threads.sift_workers, 3);
  EXPECT_EQ(c->threads.capture.cpus, std::vector<int>{1});
  auto bad = load(std::string(kMinimal) + "[threads]\nbroadcast = { queue_depth = 4 }\n");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("threads.broadcast.queue_depth: unknown key"), std::string::npos);
  auto spin = load(std::string(kMinimal) + "[threads]\nfusion = { spin_us = 20000 }\n");
  ASSERT_FALSE(spin);
  EXPECT_NE(spin.error().message().find("threads.fusion.spin_us"), std::string::npos) << spin.error().message();
  EXPECT_NE(spin.error().message().find("10000"), std::string::npos) << spin.error().message();
}

TEST(Config, SyntheticParamsAreChecked) {
  auto c = load(
      std::string(kMinimal).replace(std::string(kMinimal).find("driver = \"v4l2\""), 15, "driver = \"synthetic\"") +
      "[[scene.object]]\nname = \"a\"\nimage = \"a.ppm\"\n");
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_EQ(c->cameras[0].settings.width, 640);
  auto bad = load(std::string(kMinimal) + "[camera.params]\n");  // attaches to the last camera (aravis): free-form
  EXPECT_TRUE(bad) << bad.error().message();
}

TEST(Config, RuntimeParams) {
  auto c = load(std::string(kMinimal) + "[sift]\noctaves = 1\n[search]\n");
  EXPECT_FALSE(c);  // [search] twice is a TOML error
  auto d = load(std::string(kMinimal) + "[sift]\noctaves = 1\n");
  ASSERT_TRUE(d);
  const RuntimeParams p = runtime_params(*d);
  EXPECT_EQ(p.octaves, 1);
  EXPECT_EQ(p.bins, 9);
  EXPECT_EQ(p.cutoff, 100);
}

}  // namespace
}  // namespace rangesift::config
