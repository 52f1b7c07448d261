// Timeout derivation, camera-clock mapping and wire-format conversion shared by all drivers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "camera/convert.hpp"
#include "camera/timeouts.hpp"
#include "camera/timestamp_mapper.hpp"

namespace rangesift::camera {
namespace {

TEST(Timeouts, ExplicitTimeoutWins) {
  Settings s;
  s.frame_timeout_ns = 123;
  s.fps = 30;
  EXPECT_EQ(derive_frame_timeout("c", s, 0).value(), 123);
}

TEST(Timeouts, FreeRunScalesWithFrameRateAndExposure) {
  Settings s;
  s.fps = 20;
  s.exposure_us = 5000;
  TimeoutPolicy p;
  p.periods = 3;
  EXPECT_EQ(derive_frame_timeout("c", s, 0, p).value(), 150'000'000 + 5'000'000);
  s.fps = 0;  // falls back to what the camera reports
  EXPECT_EQ(derive_frame_timeout("c", s, 10, p).value(), 300'000'000 + 5'000'000);
  auto none = derive_frame_timeout("colour", s, 0, p);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().what().find("colour"), std::string::npos);
}

TEST(Timeouts, HardwareTriggerNeedsAnExpectedRate) {
  Settings s;
  s.trigger = TriggerMode::hardware;
  auto r = derive_frame_timeout("range", s, 25);  // the camera's free-run rate says nothing about the trigger
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what().find("hardware"), std::string::npos);
  s.fps = 5;
  EXPECT_EQ(derive_frame_timeout("range", s, 25).value(), 600'000'000);
}

TEST(Timeouts, SoftwareTriggerFromExposureAndFloor) {
  Settings s;
  s.trigger = TriggerMode::software;
  s.exposure_us = 1000;
  TimeoutPolicy p;
  p.transfer_ns = 4'000'000;
  p.software_margin = 2;
  EXPECT_EQ(derive_frame_timeout("c", s, 0, p).value(), 10'000'000);
  p.floor_ns = 50'000'000;
  EXPECT_EQ(derive_frame_timeout("c", s, 0, p).value(), 50'000'000);
  EXPECT_FALSE(derive_frame_timeout("c", Settings{.trigger = TriggerMode::software}, 0, {}));
}

TEST(TimestampMapper, TracksTheSmallestLatency) {
  TimestampMapper m(0.0);
  const Nanos epoch = 1'000'000'000'000;  // camera clock: unrelated epoch
  const Nanos mono0 = 5'000'000'000;
  // Latencies 3 ms, 1 ms, 7 ms: the mapping settles on the 1 ms one and never maps past the dequeue time.
  EXPECT_EQ(m.map(epoch, mono0 + 3'000'000), mono0 + 3'000'000);
  EXPECT_EQ(m.map(epoch + 10'000'000, mono0 + 11'000'000), mono0 + 11'000'000);
  const Nanos t = m.map(epoch + 20'000'000, mono0 + 27'000'000);
  EXPECT_EQ(t, mono0 + 21'000'000);
  EXPECT_LE(t, mono0 + 27'000'000);
}

TEST(TimestampMapper, CameraClockResetStartsANewEpoch) {
  TimestampMapper m;
  (void)m.map(1'000'000, 10'000'000);
  EXPECT_EQ(m.map(500, 20'000'000), 20'000'000);  // backwards: re-based on this frame
}

TEST(TimestampMapper, CreepFollowsASlowerCameraClock) {
  TimestampMapper m(1000.0);  // allow 1000 ppm
  Nanos cam = 0, mono = 1'000'000'000;
  (void)m.map(cam, mono);
  // The camera clock runs 500 ppm slow: without creep the mapping would fall behind by 0.5 ms per second.
  for (int i = 0; i < 100; ++i) {
    cam += 99'950'000;
    mono += 100'000'000;
    const Nanos t = m.map(cam, mono);
    EXPECT_LE(t, mono);
    EXPECT_GE(t, mono - 100'000);
  }
}

PooledBuffer take(FramePool& pool) { return std::move(PooledBuffer::acquire(pool).value()); }

TEST(Convert, BayerRgBecomesTheRightColour) {
  // A uniform scene (R=200, G=100, B=50) seen through an RGGB mosaic must come out as that colour in BGR.
  const int w = 8, h = 6;
  std::vector<std::uint8_t> raw(w * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) raw[y * w + x] = (y % 2 == 0) ? (x % 2 == 0 ? 200 : 100) : (x % 2 == 0 ? 100 : 50);
  FramePool pool("t", 1, w * h * 3);
  auto out = take(pool);
  WireFrame f{WireFormat::bayer_rg8, reinterpret_cast<const std::byte*>(raw.data()), raw.size(), w, h, 0};
  ASSERT_TRUE(convert_frame(f, PixelFormat::bgr8, {}, out));
  const auto* p = reinterpret_cast<const std::uint8_t*>(out.data().data());
  const int centre = (3 * w + 4) * 3;
  EXPECT_NEAR(p[centre + 0], 50, 2);
  EXPECT_NEAR(p[centre + 1], 100, 2);
  EXPECT_NEAR(p[centre + 2], 200, 2);
  EXPECT_EQ(out.meta().stride, w * 3);
  EXPECT_EQ(out.meta().format, PixelFormat::bgr8);
}

TEST(Convert, YuyvAndRgbToBgr) {
  const int w = 4, h = 2;
  // YUYV of a neutral grey (Y=128, U=V=128) -> BT.601 video range: 1.164 * (128 - 16) = 130 in every channel.
  std::vector<std::uint8_t> yuyv(w * h * 2);
  for (std::size_t i = 0; i < yuyv.size(); ++i) yuyv[i] = 128;
  FramePool pool("t", 2, w * h * 3);
  auto a = take(pool);
  ASSERT_TRUE(convert_frame({WireFormat::yuyv, reinterpret_cast<const std::byte*>(yuyv.data()), yuyv.size(), w, h, 0},
                            PixelFormat::bgr8, {}, a));
  for (int i = 0; i < w * h * 3; ++i) EXPECT_NEAR(static_cast<int>(a.data()[i]), 130, 1);

  std::vector<std::uint8_t> rgb = {1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12,
                                   13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24};
  auto b = take(pool);
  ASSERT_TRUE(convert_frame({WireFormat::rgb8, reinterpret_cast<const std::byte*>(rgb.data()), rgb.size(), w, h, 0},
                            PixelFormat::bgr8, {}, b));
  const auto* p = reinterpret_cast<const std::uint8_t*>(b.data().data());
  EXPECT_EQ(p[0], 3);
  EXPECT_EQ(p[2], 1);
  EXPECT_EQ(p[21], 24);
}

TEST(Convert, RangeKeepsCountsAndUnit) {
  const int w = 3, h = 2;
  std::vector<std::uint16_t> raw = {0, 1000, 65535, 4000, 2, 7};
  FramePool pool("t", 2, w * h * 4);
  auto u = take(pool);
  RangeScale s{.unit_mm = 0.25, .offset_mm = 0, .invalid_high = 65535};
  ASSERT_TRUE(convert_frame({WireFormat::u16, reinterpret_cast<const std::byte*>(raw.data()), raw.size() * 2, w, h, 0},
                            PixelFormat::range_u16, s, u));
  EXPECT_EQ(std::memcmp(u.data().data(), raw.data(), raw.size() * 2), 0);
  EXPECT_FLOAT_EQ(u.meta().range_unit_mm, 0.25f);
  EXPECT_EQ(u.meta().range_invalid_high, 65535);

  auto f = take(pool);
  s.offset_mm = 100;
  ASSERT_TRUE(convert_frame({WireFormat::u16, reinterpret_cast<const std::byte*>(raw.data()), raw.size() * 2, w, h, 0},
                            PixelFormat::range_f32, s, f));
  const auto* m = reinterpret_cast<const float*>(f.data().data());
  EXPECT_EQ(m[0], 0.0f);         // no return
  EXPECT_FLOAT_EQ(m[1], 0.35f);  // 1000 * 0.25 mm + 100 mm
  EXPECT_EQ(m[2], 0.0f);         // saturated
  EXPECT_FLOAT_EQ(m[3], 1.1f);
}

TEST(Convert, RejectsBadPairsShortFramesAndSmallBuffers) {
  std::vector<std::uint8_t> raw(16);
  FramePool small("small", 1, 8);
  auto out = take(small);
  const auto* d = reinterpret_cast<const std::byte*>(raw.data());
  EXPECT_EQ(convert_frame({WireFormat::grey8, d, 16, 4, 4, 0}, PixelFormat::range_u16, {}, out).error().code(),
            Errc::unsupported);
  EXPECT_EQ(convert_frame({WireFormat::mjpeg, d, 16, 4, 4, 0}, PixelFormat::bgr8, {}, out).error().code(),
            Errc::unsupported);
  EXPECT_EQ(convert_frame({WireFormat::grey8, d, 15, 4, 4, 0}, PixelFormat::grey8, {}, out).error().code(),
            Errc::bad_input);
  auto e = convert_frame({WireFormat::grey8, d, 16, 4, 4, 0}, PixelFormat::grey8, {}, out);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().what().find("small"), std::string::npos);  // names the pool
}

}  // namespace
}  // namespace rangesift::camera
