// [calibration]: the three modes parse into CalibrationSection, and every bad value is an error that names the file,
// line, key and value.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "config/config.hpp"

namespace rangesift::config {
namespace {

// Sized cameras, so the intrinsics' sizes can be checked against them.
const char* kBase = R"([[camera]]
name = "c"
role = "colour"
driver = "v4l2"
width = 640
height = 480
[[camera]]
name = "r"
role = "range"
driver = "aravis"
width = 176
height = 144
[search]
database = "objects.rsdb"
)";  // 14 lines: the calibration text below starts on line 15

const char* kPinhole = R"([calibration]
mode = "pinhole"
range_kind = "radial"
rotation = [1, 0, 0, 0, 1, 0, 0, 0, 1]
translation_mm = [25.5, -3, 0]
[calibration.range]
fx = 250.0
fy = 250
cx = 88
cy = 72
width = 176
height = 144
[calibration.colour]
fx = 525
fy = 526
cx = 319.5
cy = 239.5
width = 640
height = 480
)";

Result<Config> load(const std::string& extra) {
  return load_text(std::string(kBase) + extra, "cal.toml", "/", nullptr);
}

// The error message of a load that must fail, or a test failure.
std::string error_of(const std::string& extra) {
  auto c = load(extra);
  EXPECT_FALSE(c) << "accepted:\n" << extra;
  return c ? std::string() : c.error().message();
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// `text` with the first occurrence of `from` replaced by `to`.
std::string with(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(CalibrationConfig, NoSectionIsColocated) {
  auto c = load("");
  ASSERT_TRUE(c) << c.error().message();
  EXPECT_EQ(c->calibration.mode, CalibrationMode::colocated);
  auto e = load("[calibration]\nmode = \"colocated\"\n");
  ASSERT_TRUE(e) << e.error().message();
  EXPECT_EQ(e->calibration.mode, CalibrationMode::colocated);
}

TEST(CalibrationConfig, LinearParses) {
  auto c = load("[calibration]\nmode = \"linear\"\nscale_x = 3.68\nscale_y = 3.33\noffset_x = -12\noffset_y = 4.5\n");
  ASSERT_TRUE(c) << c.error().message();
  const auto& k = c->calibration;
  EXPECT_EQ(k.mode, CalibrationMode::linear);
  EXPECT_DOUBLE_EQ(k.scale_x, 3.68);
  EXPECT_DOUBLE_EQ(k.scale_y, 3.33);
  EXPECT_DOUBLE_EQ(k.offset_x, -12);
  EXPECT_DOUBLE_EQ(k.offset_y, 4.5);
}

TEST(CalibrationConfig, PinholeParses) {
  auto c = load(kPinhole);
  ASSERT_TRUE(c) << c.error().message();
  const auto& k = c->calibration;
  EXPECT_EQ(k.mode, CalibrationMode::pinhole);
  EXPECT_TRUE(k.radial);
  EXPECT_DOUBLE_EQ(k.range.fx, 250);
  EXPECT_DOUBLE_EQ(k.range.fy, 250);  // an integer literal is a number too
  EXPECT_EQ(k.range.width, 176);
  EXPECT_DOUBLE_EQ(k.colour.fy, 526);
  EXPECT_DOUBLE_EQ(k.colour.cx, 319.5);
  EXPECT_EQ(k.colour.height, 480);
  EXPECT_DOUBLE_EQ(k.translation_mm[0], 25.5);
  EXPECT_DOUBLE_EQ(k.translation_mm[1], -3);
  EXPECT_DOUBLE_EQ(k.rotation[4], 1);
  EXPECT_DOUBLE_EQ(k.rotation[1], 0);
}

TEST(CalibrationConfig, FocalLengthsMustBePositive) {
  const std::string m = error_of(with(kPinhole, "fx = 250.0", "fx = 0.0"));
  EXPECT_TRUE(contains(m, "cal.toml:21:6: calibration.range.fx: 0.0: a focal length must be > 0")) << m;
  const std::string n = error_of(with(kPinhole, "fy = 526", "fy = -526"));
  EXPECT_TRUE(contains(n, "calibration.colour.fy: -526: out of range (allowed 0..1e+06)")) << n;
}

TEST(CalibrationConfig, NonFiniteNumbersAreRefused) {
  const std::string m = error_of(with(kPinhole, "cx = 319.5", "cx = nan"));
  EXPECT_TRUE(contains(m, "calibration.colour.cx: nan: out of range")) << m;
  const std::string t = error_of(with(kPinhole, "[25.5, -3, 0]", "[25.5, inf, 0]"));
  EXPECT_TRUE(contains(t, "calibration.translation_mm[1]: inf: expected a finite number")) << t;
  const std::string l = error_of("[calibration]\nmode = \"linear\"\nscale_x = inf\nscale_y = 1\n");
  EXPECT_TRUE(contains(l, "cal.toml:17:11: calibration.scale_x: inf: out of range")) << l;
}

TEST(CalibrationConfig, ImageSizesAreSaneAndMatchTheCameras) {
  const std::string m = error_of(with(kPinhole, "width = 176", "width = 0"));
  EXPECT_TRUE(contains(m, "calibration.range.width: 0: out of range (allowed 1..16384)")) << m;
  const std::string big = error_of(with(kPinhole, "height = 480", "height = 100000"));
  EXPECT_TRUE(contains(big, "calibration.colour.height: 100000: out of range (allowed 1..16384)")) << big;
  const std::string other =
      error_of(with(with(kPinhole, "width = 176", "width = 320"), "height = 144", "height = 240"));
  EXPECT_TRUE(contains(other, "calibration.range.width: 320x240: camera \"r\" delivers 176x144")) << other;
  const std::string pp = error_of(with(kPinhole, "cx = 88", "cx = 880"));
  EXPECT_TRUE(contains(pp, "calibration.range.cx: 880: far outside the image")) << pp;
}

TEST(CalibrationConfig, RotationMustBeARotation) {
  const std::string m = error_of(with(kPinhole, "[1, 0, 0, 0, 1, 0, 0, 0, 1]", "[1, 0, 0, 0, 1, 0, 0, 0, -1]"));
  EXPECT_TRUE(contains(m, "cal.toml:18:12: calibration.rotation: not a rotation")) << m;
  EXPECT_TRUE(contains(m, "det = -1")) << m;
  const std::string s = error_of(with(kPinhole, "[1, 0, 0, 0, 1, 0, 0, 0, 1]", "[1, 0, 0, 0, 1, 0, 0, 0]"));
  EXPECT_TRUE(contains(s, "calibration.rotation: (array): expected an array of 9 numbers")) << s;
  // A real rotation (30 degrees about y) is accepted.
  auto ok = load(with(kPinhole, "[1, 0, 0, 0, 1, 0, 0, 0, 1]", "[0.8660254, 0, 0.5, 0, 1, 0, -0.5, 0, 0.8660254]"));
  EXPECT_TRUE(ok) << ok.error().message();
}

TEST(CalibrationConfig, MissingAndMisplacedKeys) {
  const std::string mode = error_of("[calibration]\nscale_x = 2\n");
  EXPECT_TRUE(contains(mode, "calibration.mode: missing")) << mode;
  const std::string bad_mode = error_of("[calibration]\nmode = \"affine\"\n");
  EXPECT_TRUE(contains(bad_mode, "calibration.mode: \"affine\": expected one of colocated, linear, pinhole"))
      << bad_mode;
  const std::string missing =
      error_of(std::string(kPinhole).substr(0, std::string(kPinhole).find("[calibration.colour]")));
  EXPECT_TRUE(contains(missing, "calibration.colour: missing")) << missing;
  const std::string no_fx = error_of(with(kPinhole, "fx = 525\n", ""));
  EXPECT_TRUE(contains(no_fx, "calibration.colour.fx: missing")) << no_fx;
  const std::string misplaced = error_of("[calibration]\nmode = \"linear\"\nscale_x = 2\nscale_y = 2\nrotation = []\n");
  EXPECT_TRUE(contains(misplaced, "calibration.rotation: only with mode = \"pinhole\"")) << misplaced;
  const std::string unknown = error_of(with(kPinhole, "fx = 525\n", "fx = 525\nk1 = 0.1\n"));
  EXPECT_TRUE(contains(unknown, "calibration.colour.k1: unknown key")) << unknown;
  const std::string scale = error_of("[calibration]\nmode = \"linear\"\nscale_x = 0\nscale_y = 2\n");
  EXPECT_TRUE(contains(scale, "calibration.scale_x: 0: must be > 0")) << scale;
}

TEST(CalibrationConfig, EnvironmentOverridesAKey) {
  std::string var = "RANGESIFT__CALIBRATION__RANGE__FX=0";
  char* env[] = {var.data(), nullptr};
  auto c = load_text(std::string(kBase) + kPinhole, "cal.toml", "/", env);
  ASSERT_FALSE(c);
  EXPECT_TRUE(contains(c.error().message(), "RANGESIFT__CALIBRATION__RANGE__FX=0 (environment): calibration.range.fx"))
      << c.error().message();
}

// The two commented examples in config/rangesift.toml, uncommented, are valid calibrations of the documented cameras.
TEST(CalibrationConfig, DocumentedExamplesParse) {
  std::ifstream in(std::string(RANGESIFT_SOURCE_DIR) + "/config/rangesift.toml");
  ASSERT_TRUE(in);
  std::vector<std::string> examples;
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line == "# [calibration]") {
      examples.emplace_back();
      inside = true;
    }
    if (inside && (line.size() < 2 || line.rfind("# ", 0) != 0)) inside = false;
    if (inside) examples.back() += line.substr(2) + "\n";
  }
  ASSERT_EQ(examples.size(), 2u);
  const std::string cameras =
      "[[camera]]\nname = \"c\"\nrole = \"colour\"\ndriver = \"v4l2\"\nwidth = 1296\nheight = 964\n"
      "[[camera]]\nname = \"r\"\nrole = \"range\"\ndriver = \"aravis\"\nwidth = 176\nheight = 144\n"
      "[search]\ndatabase = \"x.rsdb\"\n";
  auto linear = load_text(cameras + examples[0], "rangesift.toml", "/", nullptr);
  ASSERT_TRUE(linear) << linear.error().message() << "\n" << examples[0];
  EXPECT_EQ(linear->calibration.mode, CalibrationMode::linear);
  EXPECT_DOUBLE_EQ(linear->calibration.scale_x, 7.364);
  auto pinhole = load_text(cameras + examples[1], "rangesift.toml", "/", nullptr);
  ASSERT_TRUE(pinhole) << pinhole.error().message() << "\n" << examples[1];
  EXPECT_EQ(pinhole->calibration.mode, CalibrationMode::pinhole);
  EXPECT_EQ(pinhole->calibration.colour.width, 1296);
  EXPECT_DOUBLE_EQ(pinhole->calibration.translation_mm[0], 25.0);
}

}  // namespace
}  // namespace rangesift::config
