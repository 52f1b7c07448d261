// GreyAreaShrink: the fused BGR -> grey + area shrink. SIMD (every compiled target this CPU runs) against the scalar
// reference, bit for bit, on odd sizes, ROIs and factors; against cv::cvtColor + cv::resize(INTER_AREA) within the
// documented tolerance (identical for whole-number factors).
#include "segment/grey_area_shrink.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "hwy/targets.h"

namespace rangesift::segment {
namespace {

cv::Mat random_bgr(cv::RNG& rng, cv::Size size, bool smooth) {
  cv::Mat bgr(size, CV_8UC3);
  rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
  if (smooth) cv::GaussianBlur(bgr, bgr, cv::Size(0, 0), 2.0);  // natural-image-like content, not only noise
  return bgr;
}

cv::Mat opencv_reference(const cv::Mat& bgr, cv::Size dst) {
  cv::Mat grey, out;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::resize(grey, out, dst, 0, 0, cv::INTER_AREA);
  return out;
}

TEST(GreyAreaShrink, SimdEqualsScalarReferenceOnEveryTarget) {
  const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
  ASSERT_FALSE(targets.empty());
  cv::RNG rng(7);
  const cv::Mat big = random_bgr(rng, cv::Size(700, 500), false);
  for (const std::int64_t target : targets) {
    hwy::SetSupportedTargetsForTest(target);
    GreyAreaShrink simd, scalar;
    for (int i = 0; i < 150; ++i) {
      // Widths around every lane count (1..70) and larger, an ROI at an odd offset (row stride != width * 3).
      const int w = i < 70 ? i + 1 : rng.uniform(1, 600);
      const int h = rng.uniform(1, 300);
      const cv::Rect roi(rng.uniform(0, big.cols - w + 1), rng.uniform(0, big.rows - h + 1), w, h);
      const cv::Mat src = big(roi);
      const double s = i % 5 == 0 ? 1.0 / (2 + i % 4) : rng.uniform(0.03, 1.0);
      const cv::Size dst_size(std::max(1, static_cast<int>(w * s)), std::max(1, static_cast<int>(h * s)));
      cv::Mat a(dst_size, CV_8UC1), b(dst_size, CV_8UC1);
      simd.process(src, a);
      scalar.process(src, b, /*scalar_reference=*/true);
      ASSERT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << hwy::TargetName(target) << ": " << roi << " -> " << dst_size;
    }
  }
  hwy::SetSupportedTargetsForTest(0);  // back to the CPU's own targets
}

TEST(GreyAreaShrink, WholeNumberFactorsAreOpenCvExactly) {
  cv::RNG rng(11);
  GreyAreaShrink shrink;
  for (int i = 0; i < 120; ++i) {
    const int fx = 2 + i % 4, fy = 2 + (i / 4) % 3;
    const int f = i % 2 == 0 ? fx : fy;  // both the same factor (OpenCV's 2x2 path included) and different ones
    const cv::Size dst_size(rng.uniform(1, 150), rng.uniform(1, 120));
    const cv::Mat bgr = random_bgr(rng, cv::Size(dst_size.width * fx, dst_size.height * f), i % 3 == 0);
    cv::Mat out(dst_size, CV_8UC1);
    shrink.process(bgr, out);
    ASSERT_EQ(cv::norm(out, opencv_reference(bgr, dst_size), cv::NORM_INF), 0.0) << bgr.size() << " -> " << dst_size;
  }
}

TEST(GreyAreaShrink, OtherFactorsWithinOneGreyLevelOfOpenCv) {
  cv::RNG rng(13);
  GreyAreaShrink shrink;
  double differing = 0, total = 0;
  for (int i = 0; i < 300; ++i) {
    const cv::Size src_size(rng.uniform(1, 500), rng.uniform(1, 400));
    const cv::Mat bgr = random_bgr(rng, src_size, i % 2 == 0);
    const double s = rng.uniform(0.05, 1.0);
    const cv::Size dst_size(std::max(1, static_cast<int>(src_size.width * s)),
                            std::max(1, static_cast<int>(src_size.height * s)));
    cv::Mat out(dst_size, CV_8UC1);
    shrink.process(bgr, out);
    const cv::Mat ref = opencv_reference(bgr, dst_size);
    ASSERT_LE(cv::norm(out, ref, cv::NORM_INF), 1.0) << src_size << " -> " << dst_size;
    differing += cv::countNonZero(out != ref);
    total += static_cast<double>(out.total());
  }
  // Only values within ~0.01 of a rounding boundary may round the other way (measured: 1433 of 6.1 M pixels).
  EXPECT_LT(differing / total, 0.002) << differing << " of " << total << " pixels differ";
}

TEST(GreyAreaShrink, FlatAreaStaysFlat) {
  GreyAreaShrink shrink;
  for (const int v : {0, 1, 127, 200, 255}) {
    const cv::Mat bgr(cv::Size(333, 217), CV_8UC3, cv::Scalar(v, v, v));
    cv::Mat out(cv::Size(101, 71), CV_8UC1);
    shrink.process(bgr, out);
    EXPECT_EQ(cv::countNonZero(out != v), 0) << v;
  }
}

TEST(GreyAreaShrink, ReusedTablesGiveTheSameResult) {
  GreyAreaShrink shrink;
  shrink.reserve(cv::Size(640, 480));
  cv::RNG rng(17);
  const cv::Mat bgr = random_bgr(rng, cv::Size(640, 480), false);
  cv::Mat out(cv::Size(211, 157), CV_8UC1);
  // The tables live in members: the same call twice gives the same pixels from the reused buffers.
  shrink.process(bgr, out);
  const cv::Mat first = out.clone();
  cv::Mat part = out(cv::Rect(0, 0, 97, 61));
  shrink.process(bgr(cv::Rect(3, 5, 300, 200)), part);
  shrink.process(bgr, out);
  EXPECT_EQ(cv::norm(out, first, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace rangesift::segment
