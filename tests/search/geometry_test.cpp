#include <gtest/gtest.h>

#include <random>

#include "search/geometry.hpp"

namespace rangesift::search {
namespace {

TEST(Geometry, FindsTheInliersOfAHomographyAmongOutliers) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> pos(0.f, 500.f);
  std::normal_distribution<float> jitter(0.f, 1.f);
  // A perspective view: rotation, scale, shear, mild projective terms.
  const double h[9] = {0.9, -0.2, 40, 0.15, 1.1, -25, 2e-4, -1e-4, 1};
  std::vector<PointMatch> m;
  for (int i = 0; i < 60; ++i) {
    const float x = pos(rng), y = pos(rng);
    const double w = h[6] * x + h[7] * y + h[8];
    m.push_back({x, y, float((h[0] * x + h[1] * y + h[2]) / w) + jitter(rng),
                 float((h[3] * x + h[4] * y + h[5]) / w) + jitter(rng)});
  }
  for (int i = 0; i < 140; ++i) m.push_back({pos(rng), pos(rng), pos(rng), pos(rng)});  // 70 % outliers
  std::shuffle(m.begin(), m.end(), rng);
  const std::uint32_t inliers = homography_inliers(m);
  EXPECT_GE(inliers, 57u);
  EXPECT_LE(inliers, 66u);  // a few outliers may fall within the threshold by chance
}

TEST(Geometry, RandomMatchesHaveFewInliers) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<float> pos(0.f, 500.f);
  std::vector<PointMatch> m;
  for (int i = 0; i < 100; ++i) m.push_back({pos(rng), pos(rng), pos(rng), pos(rng)});
  EXPECT_LT(homography_inliers(m), 8u);
  EXPECT_EQ(homography_inliers(std::span(m).first(3)), 0u);
}

}  // namespace
}  // namespace rangesift::search
