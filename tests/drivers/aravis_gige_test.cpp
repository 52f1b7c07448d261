// The Aravis driver over real GigE Vision (GVCP control + GVSP stream on UDP) against Aravis' ArvGvFakeCamera
// simulator, run in-process. The whole process first moves into a private network namespace with only `lo`
// (see main below): discovery broadcasts never leave it. Covers a ToF camera sending Coord3D_C16 with Scan3d
// scaling (GenICam XML in data/aravis-tof-camera.xml, frames filled by our own pattern), packet loss, and a
// camera that disappears and comes back.
#include <arv.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "aravis/aravis_camera.hpp"
#include "camera/recovery_ladder.hpp"
#include "netns.hpp"

namespace rangesift::camera::aravis {
namespace {

const std::string kTofXml = std::string(RANGESIFT_SOURCE_DIR) + "/tests/drivers/data/aravis-tof-camera.xml";
constexpr int kW = 176, kH = 144;  // the thesis' ToF camera
constexpr std::uint16_t kInvalid = 0xffff;

std::uint16_t depth_at(int x, int y, std::uint64_t frame_id) {
  if (x == 0 && y == 0) return kInvalid;  // one saturated pixel per frame
  return static_cast<std::uint16_t>(1000 + 4 * x + 7 * y + frame_id % 1000);
}

// ArvFakeCameraFillPattern: depth ramps that change with the frame id, so a stale or torn frame shows.
void fill_depth(ArvBuffer* buffer, void*, guint32, guint32, ArvPixelFormat) {
  const int w = arv_buffer_get_image_width(buffer), h = arv_buffer_get_image_height(buffer);
  // The simulator's own buffer: arv_buffer_get_data() is const for readers, we are its writer here.
  auto* p = static_cast<std::uint16_t*>(const_cast<void*>(arv_buffer_get_data(buffer, nullptr)));
  const std::uint64_t id = arv_buffer_get_frame_id(buffer);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) p[y * w + x] = depth_at(x, y, id);
}

// One simulated camera on 127.0.0.1 (GVCP port 3956), optionally with a GenICam file and packet loss.
class Simulator {
 public:
  Simulator(const char* serial, const std::string& xml, double loss = 0.0) {
    sim_ = ARV_GV_FAKE_CAMERA(g_object_new(ARV_TYPE_GV_FAKE_CAMERA, "interface-name", "127.0.0.1", "serial-number",
                                           serial, "genicam-filename", xml.empty() ? nullptr : xml.c_str(),
                                           "gvsp-lost-ratio", loss, nullptr));
    if (!xml.empty()) arv_fake_camera_set_fill_pattern(arv_gv_fake_camera_get_fake_camera(sim_), fill_depth, nullptr);
  }
  ~Simulator() { g_object_unref(sim_); }
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;
  [[nodiscard]] bool running() const { return arv_gv_fake_camera_is_running(sim_); }

 private:
  ArvGvFakeCamera* sim_ = nullptr;
};

CameraConfig tof_config(const char* device) {
  CameraConfig c;
  c.name = "range";
  c.role = Role::range;
  c.driver = Driver::aravis;
  c.device = device;
  c.settings.width = kW;
  c.settings.height = kH;
  c.settings.fps = 30;
  c.settings.format = PixelFormat::range_u16;
  c.options["interfaces"] = "GigEVision";
  return c;
}

// The stream starts asynchronously and a loaded machine can miss the first frame's timeout: allow a few.
bool first_frame_arrives(AravisCamera& cam, FramePool& pool) {
  for (int i = 0; i < 20; ++i)
    if (cam.dequeue(pool, 0)) return true;
  return false;
}

int wrong_depth_pixels(const PooledBuffer& f) {
  const FrameMeta& m = f.pool()->meta(f.index());
  const auto* p = reinterpret_cast<const std::uint16_t*>(f.pool()->data(f.index()).data());
  // The driver's frame id is the 16-bit GVSP block id extended to 64 bits: the simulator's id modulo 65536.
  int wrong = 0;
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) wrong += p[y * m.width + x] != depth_at(x, y, m.frame_id % 65536);
  return wrong;
}

class AravisGige : public ::testing::Test {
 protected:
  void SetUp() override {
    arv_enable_interface("GigEVision");
    arv_disable_interface("USB3Vision");
    arv_disable_interface("Fake");
  }
  FramePool pool_{"range", 4, kW* kH * 4};
};

TEST_F(AravisGige, DiscoveryInsideTheNamespaceFindsTheSimulator) {
  Simulator sim("TOF01", kTofXml);
  ASSERT_TRUE(sim.running());
  auto devices = list_devices(/*gige=*/true, false, false);
  bool found = false;
  for (const auto& d : devices) {
    found = found || d.serial == "TOF01";
    std::printf("found %s (%s, %s)\n", d.id.c_str(), d.address.c_str(), d.protocol.c_str());
  }
  EXPECT_TRUE(found);
}

TEST_F(AravisGige, TofCoord3dC16IsPixelExactWithScan3dUnit) {
  Simulator sim("TOF01", kTofXml);
  ASSERT_TRUE(sim.running());
  auto c = tof_config("TOF01");  // by serial number
  AravisCamera cam(c);
  ASSERT_TRUE(cam.open());
  auto st = cam.configure(c.settings);
  ASSERT_TRUE(st) << st.error().message();
  EXPECT_EQ(cam.wire_format(), WireFormat::u16);
  EXPECT_DOUBLE_EQ(cam.range_scale().unit_mm, 0.25);  // Scan3dCoordinateScale from the camera's XML
  ASSERT_TRUE(cam.start());
  int good = 0, exact = 0;
  for (int i = 0; i < 30; ++i) {
    auto f = cam.dequeue(pool_, 0);
    if (!f) continue;
    ++good;
    EXPECT_FLOAT_EQ(f->meta().range_unit_mm, 0.25f);
    EXPECT_EQ(f->meta().range_invalid_high, kInvalid);
    EXPECT_EQ(f->meta().width, kW);
    exact += wrong_depth_pixels(*f) == 0;
  }
  std::printf("ToF Coord3D_C16 %dx%d over GigE: %d/30 frames, %d pixel-exact\n", kW, kH, good, exact);
  EXPECT_GE(good, 15);
  EXPECT_EQ(exact, good);
  EXPECT_TRUE(cam.set_parameter("integration_time_us", 1500));
  EXPECT_TRUE(cam.set_parameter("amplitude_threshold", 40));
  EXPECT_EQ(arv_device_get_integer_feature_value(arv_camera_get_device(cam.native()), "AmplitudeThreshold", nullptr),
            40);
  // Read back over GVCP from the simulator's registers; the XML's Min/Max are enforced before the write.
  EXPECT_EQ(cam.get_parameter("amplitude_threshold").value_or(-1), 40);
  EXPECT_NEAR(cam.get_parameter("integration_time_us").value_or(-1), 1500, 1);
  auto over = cam.set_parameter("amplitude_threshold", 70000);
  ASSERT_FALSE(over);
  EXPECT_NE(over.error().what().find("0 .. 65535"), std::string::npos) << over.error().what();
  EXPECT_EQ(cam.get_parameter("amplitude_threshold").value_or(-1), 40);
}

TEST_F(AravisGige, StockSimulatorColourAt640x480) {
  Simulator sim("GV01", "");
  ASSERT_TRUE(sim.running());
  CameraConfig c;
  c.name = "colour";
  c.driver = Driver::aravis;
  c.device = "Aravis-Fake-GV01";
  c.settings = {.width = 640, .height = 480, .format = PixelFormat::bgr8, .fps = 30};
  c.options["interfaces"] = "GigEVision";
  c.options["pixel_format"] = "RGB8";
  AravisCamera cam(c);
  ASSERT_TRUE(cam.open());
  ASSERT_TRUE(cam.configure(c.settings));
  ASSERT_TRUE(cam.start());
  FramePool colour("colour", 4, 640 * 480 * 3);
  int good = 0;
  for (int i = 0; i < 30; ++i) good += cam.dequeue(colour, 0).has_value();
  std::printf("RGB8 640x480 @30 fps over GigE: %d/30 good frames, failures %llu\n", good,
              static_cast<unsigned long long>(cam.stats().failures));
  EXPECT_GE(good, 15);
}

TEST_F(AravisGige, PacketLossGivesCountedFailures) {
  // 2 % per packet: a 176x144x2 frame is ~37 packets, so about half the frames lose one.
  Simulator sim("TOF01", kTofXml, /*loss=*/0.02);
  ASSERT_TRUE(sim.running());
  auto c = tof_config("Aravis-Fake-TOF01");
  c.params["packet_resend"] = 0;  // the simulator does not resend anyway
  AravisCamera cam(c);
  ASSERT_TRUE(cam.open());
  ASSERT_TRUE(cam.configure(c.settings));
  ASSERT_TRUE(cam.start());
  int failed = 0, good = 0;
  for (int i = 0; i < 20; ++i) {
    auto f = cam.dequeue(pool_, 0);
    if (f) {
      ++good;
      EXPECT_EQ(wrong_depth_pixels(*f), 0);  // a frame that is delivered is whole
    } else if (f.error().code() == Errc::bad_input) {
      ++failed;
    }
  }
  std::printf("2%% packet loss: %d good, %d failed frames\n", good, failed);
  EXPECT_GT(failed, 0);
  EXPECT_GT(good, 0);
  EXPECT_EQ(cam.stats().failures, static_cast<std::uint64_t>(failed));
}

TEST_F(AravisGige, CameraThatDisappearsIsRecoveredByTheLadder) {
  auto sim = std::make_unique<Simulator>("TOF01", kTofXml);
  auto c = tof_config("Aravis-Fake-TOF01");
  AravisCamera cam(c);
  ASSERT_TRUE(cam.open());
  ASSERT_TRUE(cam.configure(c.settings));
  ASSERT_TRUE(cam.start());
  ASSERT_TRUE(first_frame_arrives(cam, pool_));

  RecoveryLadder ladder("range", {.faults_per_step = 1, .stalled_retry_every = 1});
  sim.reset();  // the camera is gone (power cut, cable pulled)
  for (int i = 0; i < 40 && !ladder.stalled(); ++i) {
    auto f = cam.dequeue(pool_, 0);
    if (f) {
      ladder.on_frame();  // frames already received before the cut
      continue;
    }
    (void)ladder.handle_fault(cam, f.error().what());
  }
  ASSERT_TRUE(ladder.stalled());  // every rung tried; the watchdog hears about it
  EXPECT_GE(ladder.steps_taken(RecoveryStep::reopen), 1u);

  sim = std::make_unique<Simulator>("TOF01", kTofXml);  // it comes back
  bool resumed = false;
  for (int i = 0; i < 40 && !resumed; ++i) {
    auto f = cam.dequeue(pool_, 0);
    if (f) {
      resumed = wrong_depth_pixels(*f) == 0;
      ladder.on_frame();
    } else {
      (void)ladder.handle_fault(cam, f.error().what());
    }
  }
  EXPECT_TRUE(resumed);
  EXPECT_FALSE(ladder.stalled());
  EXPECT_EQ(ladder.recovered_episodes(), 1u);
  EXPECT_GE(cam.stats().timeouts + cam.stats().failures, 1u);
  std::printf("recovered: %llu ladder steps, control-lost seen: %s\n",
              static_cast<unsigned long long>(ladder.total_steps()), cam.control_lost() ? "yes" : "no");
}

}  // namespace
}  // namespace rangesift::camera::aravis

int main(int argc, char** argv) {
  bool listing = false;
  for (int i = 1; i < argc; ++i) listing = listing || std::strncmp(argv[i], "--gtest_list_tests", 18) == 0;
  if (!listing && !rangesift::testing::enter_private_netns()) return 77;  // CTest: skipped
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
