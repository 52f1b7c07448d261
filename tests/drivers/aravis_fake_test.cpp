// The Aravis driver against Aravis' in-process Fake interface (no network: GigEVision and USB3Vision disabled).
// The stock fake camera fills a known diagonal ramp, value = (x + y + frame id) % 255 (Mono8; Mono16 x256), which
// makes the conversion checkable pixel by pixel.
#include <arv.h>
#include <gtest/gtest.h>

#include <cstring>

#include "aravis/aravis_camera.hpp"
#include "camera/recovery_ladder.hpp"

namespace rangesift::camera::aravis {
namespace {

// Waits in tests are generous (a loaded CI machine): the derived timeouts are checked as values, not relied on.
constexpr Nanos kWait = 2'000'000'000;

CameraConfig fake_config(PixelFormat want, const char* pixel_format = nullptr, int width = 64, int height = 48) {
  CameraConfig c;
  c.name = "fake";
  c.driver = Driver::aravis;
  c.device = "Fake_1";
  c.role = (want == PixelFormat::range_u16 || want == PixelFormat::range_f32) ? Role::range : Role::colour;
  c.settings.width = width;
  c.settings.height = height;
  c.settings.fps = 100;
  c.settings.format = want;
  if (pixel_format) c.options["pixel_format"] = pixel_format;
  return c;
}

class AravisFake : public ::testing::Test {
 protected:
  void SetUp() override {
    arv_disable_interface("GigEVision");
    arv_disable_interface("USB3Vision");
    arv_enable_interface("Fake");
  }
  static std::unique_ptr<AravisCamera> started(const CameraConfig& c) {
    auto cam = std::make_unique<AravisCamera>(c);
    EXPECT_TRUE(cam->open());
    auto st = cam->configure(c.settings);
    EXPECT_TRUE(st) << (st ? "" : st.error().message());
    EXPECT_TRUE(cam->start());
    return cam;
  }
  FramePool pool_{"fake", 4, 64 * 48 * 4};
};

TEST_F(AravisFake, Mono8ToGreyIsPixelExact) {
  auto cam = started(fake_config(PixelFormat::grey8));
  EXPECT_EQ(cam->wire_format(), WireFormat::grey8);
  EXPECT_GT(cam->frame_timeout_ns(), 0);
  Nanos last_capture = 0;
  std::uint64_t last_id = 0;
  for (int i = 0; i < 5; ++i) {
    auto f = cam->dequeue(pool_, kWait);
    ASSERT_TRUE(f) << f.error().message();
    const FrameMeta& m = f->meta();
    EXPECT_EQ(m.format, PixelFormat::grey8);
    EXPECT_EQ(m.width, 64);
    EXPECT_EQ(m.height, 48);
    EXPECT_EQ(m.stride, 64);
    EXPECT_EQ(m.status, FrameStatus::ok);
    EXPECT_LE(m.t_capture_ns, m.t_dequeue_ns);
    EXPECT_GT(m.t_capture_ns, m.t_dequeue_ns - 1'000'000'000);  // mapped onto CLOCK_MONOTONIC, not wall time
    if (i > 0) {
      EXPECT_GT(m.frame_id, last_id);
      EXPECT_GE(m.t_capture_ns, last_capture);
    }
    last_id = m.frame_id;
    last_capture = m.t_capture_ns;
    const auto raw_id = static_cast<unsigned>(m.frame_id % 65536);
    const auto* p = reinterpret_cast<const std::uint8_t*>(f->data().data());
    int wrong = 0;
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 64; ++x) wrong += p[y * 64 + x] != static_cast<std::uint8_t>((x + y + raw_id) % 255);
    EXPECT_EQ(wrong, 0) << "frame " << m.frame_id;
  }
  const Stats s = cam->stats();
  EXPECT_EQ(s.completed, 5u);
  EXPECT_EQ(s.failures, 0u);
  EXPECT_GE(cam->aravis_statistics().completed, 5u);
  EXPECT_TRUE(cam->stop());
}

TEST_F(AravisFake, Mono16ToRangeIsPixelExact) {
  auto c = fake_config(PixelFormat::range_u16);
  c.range_unit_mm = 0.5;
  auto cam = started(c);
  EXPECT_EQ(cam->wire_format(), WireFormat::u16);  // Mono16: the stock fake has no Coord3D_C16
  auto f = cam->dequeue(pool_, kWait);
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_EQ(f->meta().format, PixelFormat::range_u16);
  EXPECT_FLOAT_EQ(f->meta().range_unit_mm, 0.5f);  // no Scan3d nodes: the config's unit
  const auto id = static_cast<unsigned>(f->meta().frame_id % 65536);
  const auto* p = reinterpret_cast<const std::uint16_t*>(f->data().data());
  int wrong = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) wrong += p[y * 64 + x] != static_cast<std::uint16_t>((256u * (x + y + id)) % 65535u);
  EXPECT_EQ(wrong, 0);
}

// The fake paints the ramp index through the jet colormap: low indices are blue, high ones red. A 256-pixel-wide
// frame holds every index; checking both ends pins the channel order (and the Bayer phase).
// `swapped`: Aravis' fake paints its "BayerRG8" mosaic with B at (0,0) (arvfakecamera.c, i.e. BGGR), so a correct
// RGGB demosaic (pinned in camera_helpers_test against a true RGGB mosaic) shows that fake's red and blue exchanged.
void expect_jet_ends(const PooledBuffer& f, int width, bool swapped = false) {
  const FrameMeta& m = f.pool()->meta(f.index());
  const auto id = static_cast<int>(m.frame_id % 65536);
  const auto* base = reinterpret_cast<const std::uint8_t*>(f.pool()->data(f.index()).data());
  for (int index : {8, 245}) {  // away from the 254 -> 0 wrap, where demosaicing mixes both ends
    const int y = m.height / 2;
    int x = ((index - y - id) % 255 + 255) % 255;
    if (x < 2) x += 255;  // keep away from the left edge (Bayer interpolation); 255 + 1 < width
    ASSERT_LT(x, width - 2);
    const auto* p = base + (y * width + x) * 3;
    if ((index == 8) != swapped) {
      EXPECT_GT(p[0], 100) << "index 8 must be blue (B first in bgr8)";
      EXPECT_LT(p[2], 30);
    } else {
      EXPECT_GT(p[2], 100) << "index 245 must be red (R last in bgr8)";
      EXPECT_LT(p[0], 30);
    }
  }
}

TEST_F(AravisFake, Rgb8ToBgr) {
  auto cam = started(fake_config(PixelFormat::bgr8, "RGB8", 260, 8));
  EXPECT_EQ(cam->wire_format(), WireFormat::rgb8);
  FramePool wide("wide", 2, 260 * 8 * 3);
  auto f = cam->dequeue(wide, kWait);
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_EQ(f->meta().stride, 260 * 3);
  expect_jet_ends(*f, 260);
}

TEST_F(AravisFake, BayerRg8ToBgr) {
  auto cam = started(fake_config(PixelFormat::bgr8, "BayerRG8", 260, 8));
  EXPECT_EQ(cam->wire_format(), WireFormat::bayer_rg8);
  FramePool wide("wide", 2, 260 * 8 * 3);
  auto f = cam->dequeue(wide, kWait);
  ASSERT_TRUE(f) << f.error().message();
  expect_jet_ends(*f, 260, /*swapped=*/true);
}

TEST_F(AravisFake, PicksAColourFormatByItself) {
  auto cam = started(fake_config(PixelFormat::bgr8));
  EXPECT_EQ(cam->wire_format(), WireFormat::rgb8);  // best the stock fake offers for bgr8
}

TEST_F(AravisFake, RuntimeParametersReachTheCamera) {
  auto cam = started(fake_config(PixelFormat::grey8));
  EXPECT_TRUE(cam->set_parameter("exposure_us", 20000));
  EXPECT_DOUBLE_EQ(arv_camera_get_exposure_time(cam->native(), nullptr), 20000);
  EXPECT_TRUE(cam->set_parameter("GainRaw", 2));  // any numeric GenICam feature by name
  EXPECT_EQ(arv_device_get_integer_feature_value(arv_camera_get_device(cam->native()), "GainRaw", nullptr), 2);
  auto bad = cam->set_parameter("NoSuchFeature", 1);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().what().find("NoSuchFeature"), std::string::npos);
}

TEST_F(AravisFake, RuntimeParametersReadBackAndRangeErrors) {
  auto cam = started(fake_config(PixelFormat::grey8));
  ASSERT_TRUE(cam->set_parameter("integration_time_us", 12345));
  auto back = cam->get_parameter("exposure_us");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_DOUBLE_EQ(*back, 12345);
  EXPECT_DOUBLE_EQ(*back, arv_camera_get_exposure_time(cam->native(), nullptr));
  ASSERT_TRUE(cam->set_parameter("GainRaw", 3));
  auto gain = cam->get_parameter("GainRaw");
  ASSERT_TRUE(gain) << gain.error().message();
  EXPECT_EQ(*gain, 3);

  // Out of the camera's published range: refused with the range, and the old value stays in the camera.
  auto too_long = cam->set_parameter("exposure_us", 1e12);
  ASSERT_FALSE(too_long);
  EXPECT_EQ(too_long.error().code(), Errc::invalid_argument);
  EXPECT_NE(too_long.error().what().find("out of range"), std::string::npos) << too_long.error().what();
  EXPECT_DOUBLE_EQ(arv_camera_get_exposure_time(cam->native(), nullptr), 12345);

  auto unknown = cam->get_parameter("NoSuchFeature");
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code(), Errc::not_found);
  EXPECT_EQ(cam->set_parameter("NoSuchFeature", 1).error().code(), Errc::not_found);
}

TEST_F(AravisFake, BadConfigIsAClearError) {
  auto c = fake_config(PixelFormat::grey8, "Mono12Packed");
  AravisCamera cam(c);
  ASSERT_TRUE(cam.open());
  auto st = cam.configure(c.settings);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().what().find("Mono12Packed"), std::string::npos);

  auto missing = fake_config(PixelFormat::grey8);
  missing.device = "Fake_no_such_camera";
  missing.options["interfaces"] = "Fake";
  AravisCamera none(missing);
  auto o = none.open();
  ASSERT_FALSE(o);
  EXPECT_EQ(o.error().code(), Errc::not_found);
  EXPECT_NE(o.error().what().find("Fake_no_such_camera"), std::string::npos);
}

TEST_F(AravisFake, EmptyPoolIsAnUnderrunAndNotALeak) {
  auto cam = started(fake_config(PixelFormat::grey8));
  FramePool one("one", 1, 64 * 48);
  auto held = cam->dequeue(one, kWait);
  ASSERT_TRUE(held);
  auto r = cam->dequeue(one, kWait);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), Errc::exhausted);
  EXPECT_GE(cam->stats().underruns, 1u);
  held->reset();
  EXPECT_TRUE(cam->dequeue(one, kWait));  // the Aravis buffer went back too: streaming goes on
}

TEST_F(AravisFake, LadderRestartAndReopenResumeStreaming) {
  auto cam = started(fake_config(PixelFormat::grey8));
  ASSERT_TRUE(cam->dequeue(pool_, kWait));
  ASSERT_TRUE(cam->recover(RecoveryStep::requeue));
  ASSERT_TRUE(cam->recover(RecoveryStep::restart_stream));
  ASSERT_TRUE(cam->dequeue(pool_, kWait));
  ASSERT_TRUE(cam->recover(RecoveryStep::reopen));
  auto f = cam->dequeue(pool_, kWait);
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_EQ(f->meta().width, 64);  // settings re-applied after the reopen
  EXPECT_EQ(cam->recover(RecoveryStep::usb_reset).error().code(), Errc::unsupported);
  EXPECT_EQ(cam->stats().recoveries, 3u);
}

TEST_F(AravisFake, SilentCameraTimesOutAndTheLadderBringsItBack) {
  auto cam = started(fake_config(PixelFormat::grey8));
  EXPECT_EQ(cam->frame_timeout_ns(), 30'000'000);  // 3 periods at 100 fps
  // The camera slowed to 1 fps behind the driver's back: dequeues time out; the reopen re-applies 100 fps.
  arv_camera_set_frame_rate(cam->native(), 1.0, nullptr);
  // The fake camera emits on wall-clock multiples of its period, so the first 1 fps frame may come at any moment in
  // the next second (and 100 fps frames may still be in flight). Drain those, then wait for that boundary frame: the
  // next one is a full second away, far longer than the ladder needs to climb to restart_stream.
  for (int i = 0; i < 20 && cam->dequeue(pool_, 0); ++i) {
  }
  ASSERT_TRUE(cam->dequeue(pool_, kWait));
  const std::uint64_t timeouts_before = cam->stats().timeouts;
  RecoveryLadder ladder("fake", {.faults_per_step = 2});
  int timeouts = 0;
  bool resumed = false;
  for (int i = 0; i < 100 && !resumed; ++i) {
    auto r = cam->dequeue(pool_, 0);
    if (r) {
      if (timeouts > 0) resumed = true;
      ladder.on_frame();
      continue;
    }
    ASSERT_EQ(r.error().code(), Errc::timeout) << r.error().message();
    ++timeouts;
    (void)ladder.handle_fault(*cam, r.error().what());
  }
  EXPECT_TRUE(resumed);
  EXPECT_EQ(cam->stats().timeouts - timeouts_before, static_cast<std::uint64_t>(timeouts));
  EXPECT_GE(ladder.steps_taken(RecoveryStep::requeue), 2u);
  EXPECT_EQ(ladder.steps_taken(RecoveryStep::restart_stream), 1u);
  EXPECT_EQ(ladder.recovered_episodes(), 1u);
}

TEST_F(AravisFake, ControlLostIsAFaultThatAReopenClears) {
  auto cam = started(fake_config(PixelFormat::grey8));
  ASSERT_TRUE(cam->dequeue(pool_, kWait));
  // What a GigE camera's heartbeat thread emits when the camera stops answering.
  g_signal_emit_by_name(arv_camera_get_device(cam->native()), "control-lost");
  EXPECT_TRUE(cam->control_lost());
  auto r = cam->dequeue(pool_, kWait);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), Errc::io);
  EXPECT_NE(r.error().what().find("control lost"), std::string::npos);
  ASSERT_TRUE(cam->recover(RecoveryStep::reopen));
  EXPECT_FALSE(cam->control_lost());
  EXPECT_TRUE(cam->dequeue(pool_, kWait));
}

TEST_F(AravisFake, DiscoveryListsTheFakeCameraWithoutTheNetwork) {
  auto devices = list_devices(/*gige=*/false, /*usb3=*/false, /*fake=*/true);
  ASSERT_FALSE(devices.empty());
  EXPECT_EQ(devices[0].protocol, "Fake");
}

}  // namespace
}  // namespace rangesift::camera::aravis
