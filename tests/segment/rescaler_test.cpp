#include "segment/rescaler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace rangesift::segment {
namespace {

cv::Mat test_image() {
  cv::Mat img(480, 640, CV_8UC3);
  cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(img, img, cv::Size(0, 0), 3);
  return img;
}

Segment seg_at(cv::Rect box, float d) {
  Segment s;
  s.sid = 7;
  s.box_colour = box;
  s.median_range_mm = d;
  return s;
}

TEST(Rescaler, ScaleIsDistanceOverReferenceDownOnly) {
  Rescaler r(RescaleOptions{.reference_distance_mm = 3000});
  EXPECT_FLOAT_EQ(r.scale_for(1500), 0.5f);
  EXPECT_FLOAT_EQ(r.scale_for(3000), 1.0f);
  EXPECT_FLOAT_EQ(r.scale_for(6000), 1.0f);  // farther than the reference: left alone by default
  Rescaler up(RescaleOptions{.reference_distance_mm = 3000, .allow_upscale = true});
  EXPECT_FLOAT_EQ(up.scale_for(6000), 2.0f);
}

TEST(Rescaler, OutputIsAreaResizedGreyInTheCallersBuffer) {
  const cv::Mat img = test_image();
  const cv::Rect box(100, 50, 200, 160);
  Rescaler r(RescaleOptions{.reference_distance_mm = 4000});
  cv::Mat buffer;
  auto out = r.process(img, seg_at(box, 2000), buffer);
  ASSERT_TRUE(out) << out.error().what();
  EXPECT_EQ(out->image.size(), cv::Size(100, 80));
  EXPECT_EQ(out->image.type(), CV_8UC1);
  EXPECT_EQ(out->image.data, buffer.data);
  EXPECT_FLOAT_EQ(out->scale, 0.5f);
  EXPECT_FLOAT_EQ(out->distance_mm, 2000.f);
  cv::Mat ref_small, ref;
  cv::resize(img(box), ref_small, cv::Size(100, 80), 0, 0, cv::INTER_AREA);
  cv::cvtColor(ref_small, ref, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::norm(out->image, ref, cv::NORM_INF), 0.0);
  // Warm buffer: a smaller segment reuses the same memory.
  const uchar* before = buffer.data;
  out = r.process(img, seg_at(cv::Rect(0, 0, 64, 64), 2000), buffer);
  ASSERT_TRUE(out);
  EXPECT_EQ(buffer.data, before);
  EXPECT_EQ(out->image.data, before);
}

TEST(Rescaler, ColourOutputAndUnchangedCase) {
  const cv::Mat img = test_image();
  const cv::Rect box(10, 20, 50, 40);
  Rescaler r(RescaleOptions{.reference_distance_mm = 3000, .to_grey = false});
  cv::Mat buffer;
  auto out = r.process(img, seg_at(box, 5000), buffer);
  ASSERT_TRUE(out);
  EXPECT_EQ(out->image.type(), CV_8UC3);
  EXPECT_EQ(out->image.size(), box.size());
  EXPECT_FLOAT_EQ(out->scale, 1.0f);
  EXPECT_EQ(cv::norm(out->image, img(box), cv::NORM_INF), 0.0);
}

TEST(Rescaler, PooledUserBufferIsNeverReplaced) {
  const cv::Mat img = test_image();
  std::vector<unsigned char> storage(50 * 50);
  cv::Mat user(1, static_cast<int>(storage.size()), CV_8UC1, storage.data());
  Rescaler r(RescaleOptions{.reference_distance_mm = 3000});
  auto ok = r.process(img, seg_at(cv::Rect(0, 0, 100, 100), 1500), user);  // 50x50 grey fits exactly
  ASSERT_TRUE(ok) << ok.error().what();
  EXPECT_EQ(ok->image.data, storage.data());
  auto too_big = r.process(img, seg_at(cv::Rect(0, 0, 200, 200), 3000), user);
  ASSERT_FALSE(too_big);
  EXPECT_EQ(too_big.error().code(), Errc::exhausted);
  EXPECT_EQ(user.data, storage.data());
}

TEST(Rescaler, BadInput) {
  const cv::Mat img = test_image();
  Rescaler r(RescaleOptions{});
  cv::Mat buffer;
  EXPECT_FALSE(r.process(cv::Mat(), seg_at(cv::Rect(0, 0, 10, 10), 1000), buffer));
  EXPECT_FALSE(r.process(cv::Mat(10, 10, CV_32FC1), seg_at(cv::Rect(0, 0, 10, 10), 1000), buffer));
  auto outside = r.process(img, seg_at(cv::Rect(700, 10, 50, 50), 1000), buffer);
  ASSERT_FALSE(outside);
  EXPECT_NE(outside.error().what().find("outside"), std::string::npos);
  EXPECT_FALSE(r.process(img, seg_at(cv::Rect(0, 0, 100, 100), 0), buffer));
  EXPECT_FALSE(r.process(img, seg_at(cv::Rect(0, 0, 100, 100), std::nanf("")), buffer));
  EXPECT_FALSE(r.process(img, seg_at(cv::Rect(0, 0, 100, 100), -5), buffer));
  auto tiny = r.process(img, seg_at(cv::Rect(0, 0, 40, 40), 300), buffer);  // 4x4 px
  ASSERT_FALSE(tiny);
  EXPECT_NE(tiny.error().what().find("min_side_px"), std::string::npos);
  // Partly outside: clipped, not an out-of-bounds read.
  auto clipped = r.process(img, seg_at(cv::Rect(600, 440, 100, 100), 3000), buffer);
  ASSERT_TRUE(clipped);
  EXPECT_EQ(clipped->image.size(), cv::Size(40, 40));
  EXPECT_FALSE(validate(RescaleOptions{.reference_distance_mm = 0}));
  EXPECT_THROW(Rescaler(RescaleOptions{.reference_distance_mm = -1}), std::invalid_argument);
}

}  // namespace
}  // namespace rangesift::segment
