// Our allocation-free contour boxes and morphology against the OpenCV calls they replace: identical boxes in identical
// order (cv::findContours RETR_EXTERNAL + cv::boundingRect) and identical masks (cv::morphologyEx, default border),
// on random speckle, smooth blobs, nested rings and degenerate sizes.
#include "segment/external_boxes.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "segment/area_shrink.hpp"
#include "segment/binary_morphology.hpp"

namespace rangesift::segment {
namespace {

std::vector<cv::Rect> opencv_boxes(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  std::vector<cv::Rect> out;
  for (const auto& c : contours) out.push_back(cv::boundingRect(c));
  return out;
}

// Masks of several kinds, deterministic per seed.
cv::Mat random_mask(cv::RNG& rng, int kind) {
  const int w = rng.uniform(1, 90), h = rng.uniform(1, 70);
  cv::Mat m(h, w, CV_8UC1, cv::Scalar(0));
  switch (kind % 4) {
    case 0: {  // speckle of a random density
      const double p = rng.uniform(0.05, 0.95);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) m.at<std::uint8_t>(y, x) = rng.uniform(0.0, 1.0) < p ? 255 : 0;
      break;
    }
    case 1: {  // smooth blobs: blurred noise thresholded
      cv::Mat noise(h, w, CV_32FC1);
      rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
      cv::GaussianBlur(noise, noise, cv::Size(0, 0), rng.uniform(1.0, 4.0));
      cv::threshold(noise, noise, 0.5, 255, cv::THRESH_BINARY);
      noise.convertTo(m, CV_8UC1);
      break;
    }
    case 2: {  // rings with objects inside their holes (nested: must not be reported), at random places
      for (int i = rng.uniform(1, 5); i > 0; --i) {
        const cv::Point c(rng.uniform(0, w), rng.uniform(0, h));
        const int r = rng.uniform(3, 25);
        cv::circle(m, c, r, cv::Scalar(255), rng.uniform(1, 3));
        cv::circle(m, c, r / 3, cv::Scalar(255), cv::FILLED);
        if (rng.uniform(0, 2)) cv::rectangle(m, cv::Rect(c.x - r / 2, c.y - 1, 2, 2), cv::Scalar(0), cv::FILLED);
      }
      break;
    }
    default: {  // rectangles, L shapes, diagonal touches
      for (int i = rng.uniform(1, 12); i > 0; --i) {
        const cv::Rect r(rng.uniform(0, w), rng.uniform(0, h), rng.uniform(1, 20), rng.uniform(1, 20));
        cv::rectangle(m, r, cv::Scalar(rng.uniform(0, 4) == 0 ? 0 : 255), rng.uniform(0, 2) ? cv::FILLED : 1);
      }
      for (int i = rng.uniform(0, 20); i > 0; --i) m.at<std::uint8_t>(rng.uniform(0, h), rng.uniform(0, w)) = 255;
      break;
    }
  }
  return m;
}

TEST(ExternalBoxes, SameBoxesInTheSameOrderAsFindContours) {
  cv::RNG rng(12345);
  ExternalBoxes finder;
  std::vector<cv::Rect> ours;
  int nested_cases = 0;
  for (int i = 0; i < 2000; ++i) {
    const cv::Mat m = random_mask(rng, i);
    finder.find(m, ours);
    const auto ref = opencv_boxes(m);
    ASSERT_EQ(ours, ref) << "mask " << i << " (" << m.cols << "x" << m.rows << ", kind " << i % 4 << ")";
    std::vector<std::vector<cv::Point>> all;
    cv::findContours(m, all, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
    if (all.size() > ref.size()) ++nested_cases;
  }
  EXPECT_GT(nested_cases, 100) << "the masks must exercise holes and nested regions";
}

TEST(ExternalBoxes, EdgeCases) {
  ExternalBoxes finder;
  std::vector<cv::Rect> out{cv::Rect(1, 1, 1, 1)};
  finder.find(cv::Mat(5, 7, CV_8UC1, cv::Scalar(0)), out);
  EXPECT_TRUE(out.empty());
  finder.find(cv::Mat(5, 7, CV_8UC1, cv::Scalar(255)), out);
  EXPECT_EQ(out, (std::vector<cv::Rect>{cv::Rect(0, 0, 7, 5)}));
  finder.find(cv::Mat(1, 1, CV_8UC1, cv::Scalar(255)), out);
  EXPECT_EQ(out, (std::vector<cv::Rect>{cv::Rect(0, 0, 1, 1)}));
  // A larger mask after a smaller one and a ROI (non-continuous) view.
  cv::Mat big(40, 50, CV_8UC1, cv::Scalar(0));
  cv::rectangle(big, cv::Rect(5, 6, 10, 4), cv::Scalar(255), cv::FILLED);
  cv::rectangle(big, cv::Rect(30, 20, 3, 3), cv::Scalar(255), cv::FILLED);
  finder.find(big(cv::Rect(2, 2, 40, 30)), out);
  EXPECT_EQ(out, opencv_boxes(big(cv::Rect(2, 2, 40, 30)).clone()));
}

TEST(BinaryMorphology, SameMasksAsMorphologyEx) {
  cv::RNG rng(777);
  for (int radius = 1; radius <= 3; ++radius) {
    for (int shape : {cv::MORPH_ELLIPSE, cv::MORPH_RECT, cv::MORPH_CROSS}) {
      const cv::Mat kernel = cv::getStructuringElement(shape, cv::Size(2 * radius + 1, 2 * radius + 1));
      BinaryMorphology open(kernel, cv::Mat()), close(cv::Mat(), kernel), both(kernel, kernel);
      for (int i = 0; i < 150; ++i) {
        const cv::Mat m = random_mask(rng, i);
        cv::Mat ours = m.clone(), ref;
        open.apply(ours);
        cv::morphologyEx(m, ref, cv::MORPH_OPEN, kernel);
        ASSERT_EQ(cv::countNonZero(ours != ref), 0) << "open r=" << radius << " shape " << shape << " mask " << i;
        ours = m.clone();
        close.apply(ours);
        cv::morphologyEx(m, ref, cv::MORPH_CLOSE, kernel);
        ASSERT_EQ(cv::countNonZero(ours != ref), 0) << "close r=" << radius << " shape " << shape << " mask " << i;
        ours = m.clone();
        both.apply(ours);
        cv::morphologyEx(m, ref, cv::MORPH_OPEN, kernel);
        cv::morphologyEx(ref, ref, cv::MORPH_CLOSE, kernel);
        ASSERT_EQ(cv::countNonZero(ours != ref), 0) << "open+close r=" << radius << " shape " << shape << " mask " << i;
      }
    }
  }
}

// Rows of several packed words, kernels up to the config's largest radius (15), and a mask that is a view into a
// larger image (row stride != width).
TEST(BinaryMorphology, WideMasksLargeKernelsAndViews) {
  cv::RNG rng(4242);
  for (int radius : {1, 2, 7, 15}) {
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
    BinaryMorphology open(kernel, cv::Mat()), close(cv::Mat(), kernel);
    for (int i = 0; i < 12; ++i) {
      cv::Mat big(rng.uniform(40, 160), rng.uniform(64, 400), CV_8UC1);
      cv::Mat noise(big.size(), CV_32FC1);
      rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
      cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.0 + i % 4);
      cv::threshold(noise, noise, 0.5, 255, cv::THRESH_BINARY);
      noise.convertTo(big, CV_8UC1);
      const cv::Mat m = i % 3 == 0 ? big(cv::Rect(3, 1, big.cols - 5, big.rows - 2)) : big;
      for (int op : {cv::MORPH_OPEN, cv::MORPH_CLOSE}) {
        cv::Mat ref;  // on a copy: on a view OpenCV would read the host's pixels beyond it; the view is the image
        cv::morphologyEx(m.clone(), ref, op, kernel);
        cv::Mat ours = m.clone();
        if (i % 3 == 0) {  // in place on a view, as the segmenter may hand it over
          cv::Mat host = big.clone();
          ours = host(cv::Rect(3, 1, big.cols - 5, big.rows - 2));
        }
        (op == cv::MORPH_OPEN ? open : close).apply(ours);
        ASSERT_EQ(cv::countNonZero(ours != ref), 0) << "op " << op << " r=" << radius << " size " << m.size();
      }
    }
  }
}

TEST(AreaShrink, SamePixelsAsCvtColorAndResizeArea) {
  cv::RNG rng(99);
  AreaShrink shrink;
  int integer_cases = 0;
  for (int i = 0; i < 400; ++i) {
    const cv::Size src_size(rng.uniform(1, 400), rng.uniform(1, 300));
    cv::Mat bgr(src_size, CV_8UC3);
    rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
    if (i % 3 == 0) cv::GaussianBlur(bgr, bgr, cv::Size(0, 0), 2.0);  // smooth content too, not only noise
    cv::Mat grey(src_size, CV_8UC1), ref_grey;
    AreaShrink::bgr_to_grey(bgr, grey);
    cv::cvtColor(bgr, ref_grey, cv::COLOR_BGR2GRAY);
    ASSERT_EQ(cv::norm(grey, ref_grey, cv::NORM_INF), 0.0) << src_size;
    // Whole-number factors (OpenCV's fast path, 2x2 has its own rounding) and arbitrary ones.
    cv::Size dst_size;
    if (i % 4 == 0) {
      const int f = 2 + i % 3;
      if (src_size.width < f || src_size.height < f) continue;
      dst_size = cv::Size(src_size.width / f, src_size.height / f);
      grey = grey(cv::Rect(0, 0, dst_size.width * f, dst_size.height * f)).clone();
      ++integer_cases;
    } else {
      const double s = rng.uniform(0.05, 1.0);
      dst_size = cv::Size(std::max(1, static_cast<int>(src_size.width * s)),
                          std::max(1, static_cast<int>(src_size.height * s)));
    }
    cv::Mat out(dst_size, CV_8UC1), ref;
    shrink.shrink(grey, out);
    cv::resize(grey, ref, dst_size, 0, 0, cv::INTER_AREA);
    // Bit-exact where OpenCV's float accumulation has no fused multiply-add (x86-64 baseline builds); elsewhere (e.g.
    // aarch64, where GCC contracts by default) a rounding step of one grey level may differ.
#if defined(__x86_64__)
    constexpr double kTolerance = 0;
#else
    constexpr double kTolerance = 1;
#endif
    ASSERT_LE(cv::norm(out, ref, cv::NORM_INF), kTolerance) << grey.size() << " -> " << dst_size;
  }
  EXPECT_GT(integer_cases, 50);
}

}  // namespace
}  // namespace rangesift::segment
