#include "segment/median.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace rangesift::segment {
namespace {

std::uint16_t sorted_lower_median(std::vector<std::uint16_t> v) {
  std::erase(v, std::uint16_t{0});
  std::sort(v.begin(), v.end());
  return v[(v.size() - 1) / 2];
}

TEST(Median, MatchesSortOnRandomData) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = 1 + rng() % 3000;
    std::vector<std::uint16_t> v(n);
    const int spread = trial % 2 ? 65535 : 300;  // wide and narrow (one high-byte bucket) ranges
    for (auto& x : v) x = static_cast<std::uint16_t>(rng() % (spread + 1));
    if (std::all_of(v.begin(), v.end(), [](auto x) { return x == 0; })) v[0] = 5;
    ASSERT_EQ(median_u16(v), sorted_lower_median(v)) << "trial " << trial;
  }
}

TEST(Median, SkipsZeroAndEmpty) {
  std::vector<std::uint16_t> zeros(10, 0);
  EXPECT_FALSE(median_u16(zeros));
  EXPECT_FALSE(median_u16({}));
  std::vector<std::uint16_t> v{0, 0, 0, 1000, 2000, 3000, 0};
  EXPECT_EQ(median_u16(v), 2000);
  std::vector<std::uint16_t> extremes{65535, 65535, 1};
  EXPECT_EQ(median_u16(extremes), 65535);
}

TEST(Median, LabelledRoiOnlyCountsMatchingLabels) {
  cv::Mat values(4, 4, CV_16UC1, cv::Scalar(1000));
  cv::Mat labels(4, 4, CV_8UC1, cv::Scalar(2));
  values(cv::Rect(0, 0, 4, 1)).setTo(5000);
  labels(cv::Rect(0, 0, 4, 1)).setTo(3);
  EXPECT_EQ(median_u16_labelled(values, labels, 1u << 2), 1000);
  EXPECT_EQ(median_u16_labelled(values, labels, 1u << 3), 5000);
  EXPECT_FALSE(median_u16_labelled(values, labels, 1u << 4));
  labels.setTo(255);  // "no bin"
  EXPECT_FALSE(median_u16_labelled(values, labels, ~std::uint64_t{0}));
  cv::Mat wrong(4, 4, CV_32FC1);
  EXPECT_FALSE(median_u16_labelled(wrong, labels, 1));
  EXPECT_FALSE(median_u16_labelled(values, cv::Mat(3, 4, CV_8UC1), 1));
}

}  // namespace
}  // namespace rangesift::segment
