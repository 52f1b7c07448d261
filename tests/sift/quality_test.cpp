// Quality of our SIFT on the Oxford affine pairs, against OpenCV 4.6 (full
// SIFT) and VLFeat (single octave) computed in the same run: repeatability and
// ratio-test precision may not fall more than 0.02 below theirs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "sift_references.hpp"

namespace rangesift::sift {
namespace {

const std::string kOxford = std::string(RANGESIFT_DATA_DIR) + "/oxford_affine/";

struct Pair {
  const char* set;
  int to;
};

cv::Mat load(const std::string& set, int i) {
  return cv::imread(kOxford + set + "/img" + std::to_string(i) + ".png", cv::IMREAD_COLOR);
}

class OxfordQuality : public ::testing::TestWithParam<Pair> {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kOxford + "graf/img1.png")) GTEST_SKIP() << "no Oxford data at " << kOxford;
  }
};

void print(const char* who, const eval::PairScore& s) {
  std::printf("  %-22s rep %.3f (%d/%d,%d)  prec %.3f (%d/%d)\n", who, s.repeatability, s.correspondences, s.n1, s.n2,
              s.precision, s.correct, s.matches);
}

TEST_P(OxfordQuality, FullSiftAtLeastOpenCvAndSingleOctaveAtLeastVlfeat) {
  const Pair p = GetParam();
  const cv::Mat a = load(p.set, 1), b = load(p.set, p.to);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  const cv::Matx33d h = eval::read_homography(kOxford + p.set + "/H1to" + std::to_string(p.to) + "p");

  Sifter full;
  const auto ours = eval::score_pair(ref::ours(full, a), ref::ours(full, b), h, a.size(), b.size());
  const auto cv_score = eval::score_pair(ref::opencv(a), ref::opencv(b), h, a.size(), b.size());
  std::printf("%s 1->%d\n", p.set, p.to);
  print("ours full", ours);
  print("opencv full", cv_score);
  EXPECT_GE(ours.repeatability, cv_score.repeatability - 0.02);
  EXPECT_GE(ours.precision, cv_score.precision - 0.02);

  SiftOptions one;
  one.first_octave = 0;
  one.octaves = 1;
  Sifter single(one);
  const auto ours1 = eval::score_pair(ref::ours(single, a), ref::ours(single, b), h, a.size(), b.size());
  const auto vl1 = eval::score_pair(ref::vlfeat(a, 1, 0), ref::vlfeat(b, 1, 0), h, a.size(), b.size());
  print("ours single-octave", ours1);
  print("vlfeat single-octave", vl1);
  EXPECT_GE(ours1.repeatability, vl1.repeatability - 0.02);
  EXPECT_GE(ours1.precision, vl1.precision - 0.02);
}

INSTANTIATE_TEST_SUITE_P(Pairs, OxfordQuality,
                         ::testing::Values(Pair{"graf", 2}, Pair{"graf", 3}, Pair{"boat", 2}, Pair{"bikes", 2},
                                           Pair{"leuven", 2}, Pair{"ubc", 2}),
                         [](const auto& pair_info) {
                           return std::string(pair_info.param.set) + "1to" + std::to_string(pair_info.param.to);
                         });

// The thesis' rescaling claim: a single octave suffices once the object is
// brought to the reference scale.
TEST(RescaleClaim, PrescaledBoatMatchesFarBetterThanRaw) {
  if (!std::filesystem::exists(kOxford + "boat/img1.png")) GTEST_SKIP() << "no Oxford data";
  const cv::Mat a = load("boat", 1), b = load("boat", 3);
  const cv::Matx33d h = eval::read_homography(kOxford + "boat/H1to3p");
  // Linear zoom at the image centre from the Jacobian of H.
  const double cx = a.cols / 2.0, cy = a.rows / 2.0, e = 1.0;
  auto proj = [&](double x, double y) {
    const cv::Vec3d q = h * cv::Vec3d(x, y, 1);
    return cv::Vec2d(q[0] / q[2], q[1] / q[2]);
  };
  const cv::Vec2d dx = (proj(cx + e, cy) - proj(cx - e, cy)) / (2 * e),
                  dy = (proj(cx, cy + e) - proj(cx, cy - e)) / (2 * e);
  const double zoom = std::sqrt(std::abs(dx[0] * dy[1] - dx[1] * dy[0]));
  ASSERT_LT(zoom, 0.95);
  cv::Mat small;
  cv::resize(a, small, cv::Size(), zoom, zoom, cv::INTER_AREA);
  // Coordinates in `small` are zoom * image-1 coordinates (pixel-centre
  // convention of INTER_AREA ignored: < 0.1 px).
  const cv::Matx33d s_inv(1 / zoom, 0, 0, 0, 1 / zoom, 0, 0, 0, 1);
  const cv::Matx33d h_small = h * s_inv;

  SiftOptions one;
  one.first_octave = 0;
  one.octaves = 1;
  Sifter single(one);
  const auto pb = ref::ours(single, b);
  const auto raw = eval::score_pair(ref::ours(single, a), pb, h, a.size(), b.size());
  const auto scaled = eval::score_pair(ref::ours(single, small), pb, h_small, small.size(), b.size());
  std::printf("boat 1->3 zoom %.3f\n", zoom);
  print("single-octave raw", raw);
  print("single-octave prescaled", scaled);
  // Measured: repeatability 0.42 -> 0.57, correct matches +40 %, precision 0.94 -> 0.97.
  EXPECT_GT(scaled.repeatability, raw.repeatability + 0.1);
  EXPECT_GT(scaled.correct, raw.correct * 13 / 10);
  EXPECT_GT(scaled.precision, raw.precision);
}

}  // namespace
}  // namespace rangesift::sift
