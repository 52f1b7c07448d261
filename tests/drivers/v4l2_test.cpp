// The V4L2 driver against the in-process fake UVC device: negotiation, mmap streaming, conversion of real frames
// (cross-checked against libv4lconvert driven through the same fake device), controls, timestamps and recovery.
#include <gtest/gtest.h>
#include <libv4lconvert.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "camera/factory.hpp"
#include "camera/recovery_ladder.hpp"
#include "fake_uvc_device.hpp"
#include "v4l2/v4l2_camera.hpp"

namespace rangesift::camera::v4l2 {
namespace {

using testing::FakeCameraModel;
using testing::FakeUvcDevice;

const char* kDev = "/dev/video-fake";

CameraConfig config(PixelFormat want = PixelFormat::bgr8, int w = 640, int h = 480) {
  CameraConfig c;
  c.name = "uvc";
  c.driver = Driver::v4l2;
  c.device = kDev;
  c.settings.width = w;
  c.settings.height = h;
  c.settings.fps = 30;
  c.settings.format = want;
  return c;
}

// Packs a BGR image as YUYV with BT.601 video-range coefficients (what UVC cameras send).
std::vector<std::uint8_t> to_yuyv(const cv::Mat& bgr) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(bgr.cols * bgr.rows * 2));
  auto clamp8 = [](double v) { return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L)); };
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; x += 2) {
      double u = 0, v = 0;
      std::uint8_t* o = &out[static_cast<std::size_t>((y * bgr.cols + x) * 2)];
      for (int k = 0; k < 2; ++k) {
        const auto p = bgr.at<cv::Vec3b>(y, x + k);
        const double b = p[0], g = p[1], r = p[2];
        o[2 * k] = clamp8(16 + (65.738 * r + 129.057 * g + 25.064 * b) / 256);
        u += 128 + (-37.945 * r - 74.494 * g + 112.439 * b) / 256;
        v += 128 + (112.439 * r - 94.154 * g - 18.285 * b) / 256;
      }
      o[1] = clamp8(u / 2);
      o[3] = clamp8(v / 2);
    }
  return out;
}

FakeUvcDevice::Filler copy_from(const std::vector<std::uint8_t>& frame) {
  return [&frame](std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t, std::uint8_t* dst, std::size_t cap,
                  std::uint32_t) {
    const std::size_t n = std::min(cap, frame.size());
    std::memcpy(dst, frame.data(), n);
    return n;
  };
}

std::unique_ptr<V4l2Camera> started(FakeUvcDevice& dev, const CameraConfig& c) {
  auto cam = std::make_unique<V4l2Camera>(c, dev);
  auto st = cam->open();
  EXPECT_TRUE(st) << st.error().message();
  st = cam->configure(c.settings);
  EXPECT_TRUE(st) << (st ? "" : st.error().message());
  st = cam->start();
  EXPECT_TRUE(st) << (st ? "" : st.error().message());
  return cam;
}

TEST(V4l2, FourccRoundTrip) {
  EXPECT_EQ(fourcc_from_string("YUYV").value(), static_cast<std::uint32_t>(V4L2_PIX_FMT_YUYV));
  EXPECT_EQ(fourcc_from_string("Z16").value(), static_cast<std::uint32_t>(V4L2_PIX_FMT_Z16));
  EXPECT_EQ(fourcc_to_string(V4L2_PIX_FMT_MJPEG), "MJPG");
  EXPECT_FALSE(fourcc_from_string("TOOLONG"));
}

TEST(V4l2, DescribeDeviceListsCapabilitiesAndFormats) {
  FakeUvcDevice dev(kDev);
  auto d = describe_device(dev, kDev);
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(d->card, "Fake UVC Camera");
  EXPECT_TRUE(d->capture && d->streaming);
  EXPECT_EQ(d->formats, (std::vector<std::uint32_t>{V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG}));
  EXPECT_EQ(describe_device(dev, "/dev/video9").error().code(), Errc::not_found);
  EXPECT_EQ(dev.open_count(), 0);
}

TEST(V4l2, NegotiatesFormatSizeAndRate) {
  FakeUvcDevice dev(kDev);
  auto c = config(PixelFormat::bgr8, 600, 470);
  c.settings.fps = 17;
  auto cam = started(dev, c);
  EXPECT_EQ(cam->pixel_format(), static_cast<std::uint32_t>(V4L2_PIX_FMT_YUYV));  // not MJPEG
  EXPECT_EQ(cam->width(), 640);                                                   // nearest offered size
  EXPECT_EQ(cam->height(), 480);
  EXPECT_EQ(dev.timeperframe().denominator, 18u);                // nearest offered rate
  EXPECT_EQ(cam->frame_timeout_ns(), 3 * 1'000'000'000LL / 17);  // 3 periods of the asked-for rate
  EXPECT_EQ(cam->buffer_count(), 4u);
  EXPECT_EQ(dev.mapped(), 4);
  EXPECT_TRUE(dev.streaming());
  EXPECT_TRUE(cam->stop());
  EXPECT_EQ(dev.mapped(), 0);
  EXPECT_FALSE(dev.streaming());
}

TEST(V4l2, ExplicitAndImpossibleFormatsAreClearErrors) {
  FakeUvcDevice dev(kDev);
  auto c = config();
  c.options["pixel_format"] = "RGB3";
  V4l2Camera cam(c, dev);
  ASSERT_TRUE(cam.open());
  auto st = cam.configure(c.settings);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().what().find("RGB3"), std::string::npos);

  FakeUvcDevice mjpeg_only(kDev, FakeCameraModel{.formats = {V4L2_PIX_FMT_MJPEG}});
  V4l2Camera m(config(), mjpeg_only);
  ASSERT_TRUE(m.open());
  st = m.configure(config().settings);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().what().find("MJPG"), std::string::npos);

  auto depth = config(PixelFormat::range_u16);
  V4l2Camera d(depth, dev);  // a colour camera asked for range
  ASSERT_TRUE(d.open());
  EXPECT_EQ(d.configure(depth.settings).error().code(), Errc::unsupported);

  auto missing = config();
  missing.device = "/dev/video42";
  EXPECT_EQ(V4l2Camera(missing, dev).open().error().code(), Errc::not_found);
}

cv::Mat real_frame(int w, int h) {
  const std::string path = std::string(RANGESIFT_DATA_DIR) + "/oxford_affine/graf/img1.png";
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty()) return {};
  cv::Mat out;
  cv::resize(img, out, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  return out;
}

TEST(V4l2, RealYuyvFrameMatchesLibv4lconvert) {
  const cv::Mat scene = real_frame(640, 480);
  if (scene.empty()) GTEST_SKIP() << "shared data not found under " << RANGESIFT_DATA_DIR;
  const auto yuyv = to_yuyv(scene);
  FakeUvcDevice dev(kDev);
  dev.set_filler(copy_from(yuyv));
  auto cam = started(dev, config());
  FramePool pool("colour", 2, 640 * 480 * 3);
  auto f = cam->dequeue(pool, 0);
  ASSERT_TRUE(f) << f.error().message();
  const cv::Mat ours(480, 640, CV_8UC3, f->data().data(), static_cast<std::size_t>(f->meta().stride));

  // libv4lconvert on the same fake device: it negotiates through our ENUM_FMT/TRY_FMT and decodes the same bytes.
  const int fd = dev.open(kDev, 0);
  v4lconvert_data* conv = v4lconvert_create_with_dev_ops(fd, &dev, FakeUvcDevice::v4lconvert_ops());
  ASSERT_NE(conv, nullptr);
  v4l2_format want{}, src{};
  want.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  want.fmt.pix.width = 640;
  want.fmt.pix.height = 480;
  want.fmt.pix.pixelformat = V4L2_PIX_FMT_BGR24;
  ASSERT_EQ(v4lconvert_try_format(conv, &want, &src), 0) << v4lconvert_get_error_message(conv);
  EXPECT_EQ(src.fmt.pix.pixelformat, static_cast<std::uint32_t>(V4L2_PIX_FMT_YUYV));  // what the camera must send
  // An application now sets `src` on the device; the driver's answer carries the real line length.
  EXPECT_EQ(src.fmt.pix.width, 640u);
  src.fmt.pix = dev.format();
  cv::Mat ref(480, 640, CV_8UC3);
  const int n = v4lconvert_convert(conv, &src, &want, const_cast<std::uint8_t*>(yuyv.data()),
                                   static_cast<int>(yuyv.size()), ref.data, static_cast<int>(ref.total() * 3));
  ASSERT_EQ(n, 640 * 480 * 3) << v4lconvert_get_error_message(conv);
  v4lconvert_destroy(conv);
  dev.close(fd);

  // libv4lconvert decodes YUYV as full range, OpenCV (and V4L2's default quantization for YUV) as limited range
  // (Y 16..235): the two agree once ours is mapped back to full range, ref ~ ours * 219/255 + 16.
  cv::Mat ours_full;
  ours.convertTo(ours_full, CV_8UC3, 219.0 / 255.0, 16.0);
  cv::Mat diff;
  cv::absdiff(ours_full, ref, diff);
  // Saturated colours clip differently (ours clips before the mapping), so compare the bulk, not the worst value.
  cv::Mat far;
  cv::threshold(diff.reshape(1), far, 8, 1, cv::THRESH_BINARY);
  EXPECT_LT(cv::mean(diff)[0], 3.0);
  EXPECT_LT(cv::countNonZero(far), static_cast<int>(diff.total() * diff.channels() * 3 / 100))
      << "OpenCV and libv4lconvert YUYV decoders disagree beyond the range convention";
  cv::absdiff(ours, scene, diff);
  EXPECT_LT(cv::mean(diff)[0], 6.0) << "decoded frame far from the scene it was encoded from";
}

TEST(V4l2, MjpegIsDecodedOnlyWhenAskedFor) {
  const cv::Mat scene = real_frame(640, 480);
  if (scene.empty()) GTEST_SKIP() << "shared data not found under " << RANGESIFT_DATA_DIR;
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", scene, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90});
  FakeUvcDevice dev(kDev, FakeCameraModel{.formats = {V4L2_PIX_FMT_MJPEG}});
  dev.set_filler(copy_from(jpeg));
  auto c = config();
  c.options["mjpeg"] = "sometimes";
  V4l2Camera bad(c, dev);
  ASSERT_TRUE(bad.open());
  auto st = bad.configure(c.settings);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().what().find("sometimes"), std::string::npos);

  c.options["mjpeg"] = "decode";
  auto cam = started(dev, c);
  EXPECT_EQ(cam->pixel_format(), static_cast<std::uint32_t>(V4L2_PIX_FMT_MJPEG));
  FramePool pool("colour", 2, 640 * 480 * 3);
  auto f = cam->dequeue(pool, 0);
  ASSERT_TRUE(f) << f.error().message();
  const cv::Mat ours(480, 640, CV_8UC3, f->data().data(), static_cast<std::size_t>(f->meta().stride));
  cv::Mat diff;
  cv::absdiff(ours, scene, diff);
  EXPECT_LT(cv::mean(diff)[0], 6.0);

  std::vector<std::uint8_t> garbage(1000, 0x55);  // not a JPEG: a counted failure, then streaming goes on
  dev.set_filler(copy_from(garbage));
  auto g = cam->dequeue(pool, 0);
  ASSERT_FALSE(g);
  EXPECT_EQ(g.error().code(), Errc::bad_input);
  EXPECT_EQ(cam->stats().failures, 1u);
}

TEST(V4l2, RealDepthFrameZ16IsPixelExact) {
  const std::string path = std::string(RANGESIFT_DATA_DIR) + "/pcl_organized_rgbd/converted/five_people_depth_mm.png";
  cv::Mat depth = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (depth.empty()) GTEST_SKIP() << "no " << path;
  ASSERT_EQ(depth.type(), CV_16UC1);
  const int w = depth.cols, h = depth.rows;
  std::vector<std::uint8_t> z16(depth.total() * 2);
  std::memcpy(z16.data(), depth.data, z16.size());
  FakeUvcDevice dev(kDev, FakeCameraModel{.card = "Fake depth",
                                          .formats = {V4L2_PIX_FMT_Z16},
                                          .sizes = {{static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h)}}});
  dev.set_filler(copy_from(z16));
  auto c = config(PixelFormat::range_u16, w, h);
  c.role = Role::range;
  c.range_unit_mm = 1.0;
  c.range_invalid_high = 0;  // this sensor marks no return with 0
  auto cam = started(dev, c);
  FramePool pool("range", 2, depth.total() * 2);
  auto f = cam->dequeue(pool, 0);
  ASSERT_TRUE(f) << f.error().message();
  EXPECT_EQ(f->meta().format, PixelFormat::range_u16);
  EXPECT_EQ(f->meta().camera_id, 1u);
  EXPECT_EQ(std::memcmp(f->data().data(), depth.data, z16.size()), 0);
}

TEST(V4l2, TimestampsAndFrameIds) {
  FakeUvcDevice dev(kDev);
  auto cam = started(dev, config());
  FramePool pool("colour", 2, 640 * 480 * 3);
  std::uint64_t last = 0;
  for (int i = 0; i < 3; ++i) {
    auto f = cam->dequeue(pool, 0);
    ASSERT_TRUE(f);
    EXPECT_TRUE(cam->monotonic_timestamps());
    EXPECT_LE(f->meta().t_capture_ns, f->meta().t_dequeue_ns);
    EXPECT_GT(f->meta().t_capture_ns, f->meta().t_dequeue_ns - 1'000'000'000);
    if (i > 0) {
      EXPECT_EQ(f->meta().frame_id, last + 1);
    }
    last = f->meta().frame_id;
  }
  // A camera whose timestamps are not CLOCK_MONOTONIC (here: wall clock) is mapped onto it.
  FakeUvcDevice wall(kDev, FakeCameraModel{.monotonic_timestamps = false});
  auto cam2 = started(wall, config());
  auto f = cam2->dequeue(pool, 0);
  ASSERT_TRUE(f);
  EXPECT_FALSE(cam2->monotonic_timestamps());
  EXPECT_LE(f->meta().t_capture_ns, f->meta().t_dequeue_ns);
  EXPECT_GT(f->meta().t_capture_ns, f->meta().t_dequeue_ns - 1'000'000'000);
}

TEST(V4l2, ControlsExposureGainAndByName) {
  FakeUvcDevice dev(kDev);
  auto c = config();
  c.settings.exposure_us = 5000;
  c.settings.gain_db = 12;
  auto cam = started(dev, c);
  EXPECT_EQ(dev.control(V4L2_CID_EXPOSURE_AUTO), V4L2_EXPOSURE_MANUAL);
  EXPECT_EQ(dev.control(V4L2_CID_EXPOSURE_ABSOLUTE), 50);  // 100 us units
  EXPECT_EQ(dev.control(V4L2_CID_GAIN), 12);
  EXPECT_TRUE(cam->set_parameter("exposure_us", 10000));
  EXPECT_EQ(dev.control(V4L2_CID_EXPOSURE_ABSOLUTE), 100);
  EXPECT_TRUE(cam->set_parameter("brightness", -10));
  EXPECT_EQ(dev.control(V4L2_CID_BRIGHTNESS), -10);
  auto range = cam->set_parameter("brightness", 100);
  ASSERT_FALSE(range);
  EXPECT_NE(range.error().what().find("[-64, 64]"), std::string::npos);
  EXPECT_EQ(cam->set_parameter("zoom", 1).error().code(), Errc::not_found);
  EXPECT_FALSE(cam->set_parameter("gain_db", 1000));  // ERANGE from the device
  // Read back from the device's controls.
  EXPECT_EQ(cam->get_parameter("exposure_us").value_or(-1), 10000);
  EXPECT_EQ(cam->get_parameter("gain_db").value_or(-1), 12);
  EXPECT_EQ(cam->get_parameter("brightness").value_or(0), -10);
  EXPECT_EQ(cam->get_parameter("zoom").error().code(), Errc::not_found);
}

TEST(V4l2, CorruptFramesAndIoErrorsAreCountedAndStreamingGoesOn) {
  FakeUvcDevice dev(kDev);
  auto cam = started(dev, config());
  FramePool pool("colour", 2, 640 * 480 * 3);
  dev.corrupt_next_frame();
  auto bad = cam->dequeue(pool, 0);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code(), Errc::bad_input);
  dev.fail_next_dqbuf(EIO);
  auto io = cam->dequeue(pool, 0);
  ASSERT_FALSE(io);
  EXPECT_EQ(io.error().code(), Errc::io);
  EXPECT_EQ(io.error().errnum(), EIO);
  ASSERT_TRUE(cam->dequeue(pool, 0));
  const Stats s = cam->stats();
  EXPECT_EQ(s.failures, 2u);
  EXPECT_EQ(s.completed, 1u);
}

TEST(V4l2, EmptyPoolIsAnUnderrunAndTheBufferGoesBack) {
  FakeUvcDevice dev(kDev);
  auto cam = started(dev, config());
  FramePool one("one", 1, 640 * 480 * 3);
  auto held = cam->dequeue(one, 0);
  ASSERT_TRUE(held);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(cam->dequeue(one, 0).error().code(), Errc::exhausted);
  EXPECT_EQ(cam->stats().underruns, 6u);
  held->reset();
  EXPECT_TRUE(cam->dequeue(one, 0));  // the kernel buffers were requeued: no leak after 6 underruns on 4 buffers
}

TEST(V4l2, SilentCameraClimbsTheLadderAndRestartsTheStream) {
  FakeUvcDevice dev(kDev);
  auto cam = started(dev, config());
  FramePool pool("colour", 2, 640 * 480 * 3);
  dev.set_frame_budget(0);  // the camera stops sending
  RecoveryLadder ladder("uvc", {.faults_per_step = 2});
  for (int i = 0; i < 3; ++i) {
    auto r = cam->dequeue(pool, 0);
    ASSERT_EQ(r.error().code(), Errc::timeout);
    (void)ladder.handle_fault(*cam, r.error().what());
  }
  EXPECT_EQ(ladder.steps_taken(RecoveryStep::restart_stream), 1u);
  EXPECT_EQ(dev.streamon_calls(), 2);
  dev.set_frame_budget(-1);
  ASSERT_TRUE(cam->dequeue(pool, 0));
  ladder.on_frame();
  EXPECT_EQ(cam->stats().timeouts, 3u);
  EXPECT_EQ(ladder.recovered_episodes(), 1u);
}

TEST(V4l2, UnpluggedCameraStallsAndResumesAfterReplug) {
  FakeUvcDevice dev(kDev);
  auto cam = started(dev, config());
  FramePool pool("colour", 2, 640 * 480 * 3);
  ASSERT_TRUE(cam->dequeue(pool, 0));
  dev.unplug();  // ENODEV mid-stream
  RecoveryLadder ladder("uvc", {.faults_per_step = 1, .stalled_retry_every = 1});
  for (int i = 0; i < 10 && !ladder.stalled(); ++i) {
    auto r = cam->dequeue(pool, 0);
    ASSERT_FALSE(r);
    (void)ladder.handle_fault(*cam, r.error().what());
  }
  EXPECT_TRUE(ladder.stalled());
  EXPECT_EQ(cam->recover(RecoveryStep::usb_reset).error().code(), Errc::unsupported);
  dev.replug();
  bool resumed = false;
  for (int i = 0; i < 5 && !resumed; ++i) {
    auto r = cam->dequeue(pool, 0);
    if (r) {
      resumed = true;
      ladder.on_frame();
    } else {
      (void)ladder.handle_fault(*cam, r.error().what());
    }
  }
  EXPECT_TRUE(resumed);
  EXPECT_FALSE(ladder.stalled());
  EXPECT_EQ(cam->width(), 640);  // reopened with the same settings
}

TEST(V4l2, FactoryChecksTheConfig) {
  auto c = config();
  c.device.clear();
  auto r = make_camera(c);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().what().find("uvc"), std::string::npos);
  c.device = kDev;
  EXPECT_TRUE(make_camera(c));  // built, not opened
  CameraConfig synth;
  synth.name = "s";
  synth.driver = Driver::synthetic;
  EXPECT_EQ(make_camera(synth).error().code(), Errc::unsupported);
}

}  // namespace
}  // namespace rangesift::camera::v4l2
