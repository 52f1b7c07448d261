#include "daemon/scene.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "daemon/synthetic_camera.hpp"

namespace rangesift::daemon {
namespace {

config::SceneSection one_poster(double near_mm, double far_mm, double period_s) {
  config::SceneSection s;
  s.wall_mm = 7000;
  config::SceneObject o;
  o.name = "graf";
  o.image = RANGESIFT_SOURCE_DIR "/config/demo/graf.ppm";
  o.width_mm = 600;
  o.near_mm = near_mm;
  o.far_mm = far_mm;
  o.period_s = period_s;
  s.objects.push_back(o);
  return s;
}

TEST(Scene, PinholeSizeFollowsDistance) {
  auto scene = Scene::load(one_poster(2000, 2000, 0), 0);
  ASSERT_TRUE(scene) << scene.error().message();
  const Intrinsics k = Intrinsics::from_hfov(640, 480, 60);
  const cv::Rect2d r = (*scene)->rect(0, 0, k);
  EXPECT_NEAR(r.width, k.fx * 600 / 2000, 1e-9);
  EXPECT_NEAR(r.x + r.width / 2, 320, 1e-9);
}

TEST(Scene, MovesBetweenNearAndFar) {
  auto scene = Scene::load(one_poster(2000, 5000, 10), 0);
  ASSERT_TRUE(scene);
  EXPECT_NEAR((*scene)->distance_mm(0, 0), 2000, 1e-6);
  EXPECT_NEAR((*scene)->distance_mm(0, 5'000'000'000), 5000, 1e-6);
}

TEST(Scene, RangeImageHasPosterWallDropoutsAndNoise) {
  auto scene = Scene::load(one_poster(3000, 3000, 0), 0);
  ASSERT_TRUE(scene);
  const Intrinsics k = Intrinsics::from_hfov(176, 144, 60);
  cv::Mat range(144, 176, CV_16UC1);
  RangeRender rr;
  rr.noise_fraction = 0.01;
  rr.dropout_fraction = 0.05;
  (*scene)->render_range(0, k, rr, 1, range);
  EXPECT_NEAR(range.at<std::uint16_t>(72, 88), 3000, 150);  // centre: the poster, noisy
  EXPECT_NEAR(range.at<std::uint16_t>(5, 5), 7000, 400);    // corner: the wall (or a dropout)
  const double zeros = static_cast<double>(range.total() - static_cast<std::size_t>(cv::countNonZero(range)));
  EXPECT_NEAR(zeros / static_cast<double>(range.total()), 0.05, 0.02);
  rr.max_range_mm = 6000;  // the wall is now beyond the sensor's range: saturation value
  (*scene)->render_range(0, k, rr, 2, range);
  int saturated = 0;
  for (int y = 0; y < 10; ++y) saturated += range.at<std::uint16_t>(y, 0) == rr.invalid_high;
  EXPECT_GE(saturated, 8);
}

TEST(Scene, GroundTruthNamesThePosterUnderABox) {
  auto scene = Scene::load(one_poster(2000, 2000, 0), 0);
  ASSERT_TRUE(scene);
  const Intrinsics k = Intrinsics::from_hfov(640, 480, 60);
  const cv::Rect2d r = (*scene)->rect(0, 0, k);
  EXPECT_EQ((*scene)->ground_truth(0, k, cv::Rect(r)), 0);
  EXPECT_EQ((*scene)->ground_truth(0, k, cv::Rect(0, 0, 30, 30)), -1);
}

TEST(Scene, BadPhotographIsAnErrorNamingTheFile) {
  auto s = one_poster(2000, 2000, 0);
  s.objects[0].image = "/nonexistent/x.ppm";
  auto scene = Scene::load(s, 0);
  ASSERT_FALSE(scene);
  EXPECT_NE(scene.error().message().find("/nonexistent/x.ppm"), std::string::npos);
}

TEST(SyntheticCamera, StalledCameraRecoversOnlyByReopenAfterTheStall) {
  auto scene = Scene::load(one_poster(2000, 2000, 0), monotonic_ns());
  ASSERT_TRUE(scene);
  camera::CameraConfig cc;
  cc.name = "colour";
  cc.settings.width = 64;
  cc.settings.height = 48;
  cc.settings.fps = 100;
  SyntheticCamera cam(cc, *scene);
  FramePool pool("t", 4, cam.frame_bytes());
  ASSERT_TRUE(cam.start());
  auto f = cam.dequeue(pool, 100'000'000);
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_EQ(f->meta().width, 64);
  cam.stall(200'000'000);
  EXPECT_EQ(cam.dequeue(pool, 30'000'000).error().code(), Errc::timeout);
  EXPECT_FALSE(cam.recover(camera::RecoveryStep::reopen));
  sleep_until_ns(monotonic_ns() + 220'000'000);
  EXPECT_EQ(cam.recover(camera::RecoveryStep::requeue).error().code(), Errc::unsupported);
  EXPECT_TRUE(cam.recover(camera::RecoveryStep::reopen));
  EXPECT_TRUE(cam.dequeue(pool, 100'000'000));
}

}  // namespace
}  // namespace rangesift::daemon
