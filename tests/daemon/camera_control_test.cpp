// Camera control inside the daemon: the mailbox that hands requests to a camera's capture thread, the SIGHUP
// reload plan (which changed keys are applied where, which need a restart), and the USB wiring (usb_id parsing,
// the wrapping decision, hotplug registration with no device present, the arrival path through the seam).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include "config/config.hpp"
#include "daemon/camera_mailbox.hpp"
#include "daemon/pipeline.hpp"
#include "daemon/reload.hpp"
#include "daemon/usb_wiring.hpp"

namespace rangesift::daemon {
namespace {

using namespace std::chrono_literals;
constexpr Nanos kGenerous = 20'000'000'000;  // a loaded CI machine: wait for conditions, never for a fixed time

// Records which thread called it; "exposure_us" in 0..1e6, everything else unknown.
class RecordingCamera final : public camera::Camera {
 public:
  std::string_view name() const noexcept override { return "rec"; }
  Status open() override { return {}; }
  Status configure(const camera::Settings&) override { return {}; }
  Status start() override { return {}; }
  Result<PooledBuffer> dequeue(FramePool&, Nanos) override { return fail(Errc::timeout, "no frames"); }
  Status recover(camera::RecoveryStep step) override {
    if (step == camera::RecoveryStep::reopen) ++reopens;
    return {};
  }
  Status stop() override { return {}; }
  camera::Stats stats() const override { return {}; }
  Status set_parameter(std::string_view key, double value) override {
    caller = std::this_thread::get_id();
    ++calls;
    if (key == "locked") return fail(Errc::io, "rec: locked = 1: the camera refused it: feature locked");
    if (key != "exposure_us") return fail(Errc::not_found, "rec: unknown parameter " + std::string(key));
    if (value < 0 || value > 1e6) return fail(Errc::invalid_argument, "rec: exposure_us out of range (0 .. 1e6)");
    exposure = value;
    return {};
  }
  Result<double> get_parameter(std::string_view key) override {
    caller = std::this_thread::get_id();
    if (key != "exposure_us") return fail(Errc::not_found, "rec: unknown parameter " + std::string(key));
    return exposure;
  }
  std::atomic<std::thread::id> caller{};
  std::atomic<int> calls{0};
  std::atomic<int> reopens{0};
  double exposure = 100;
};

// A stand-in capture thread: serves the mailbox between "frames".
struct CaptureThread {
  CameraMailbox& box;
  camera::Camera& cam;
  std::atomic<bool> stop{false};
  std::thread thread;
  CaptureThread(CameraMailbox& b, camera::Camera& c) : box(b), cam(c) {
    thread = std::thread([this] {
      while (!stop.load()) {
        box.serve(cam);
        std::this_thread::sleep_for(1ms);
      }
    });
  }
  ~CaptureThread() {
    stop = true;
    thread.join();
  }
};

TEST(CameraMailbox, RequestsAreAppliedOnTheCaptureThreadAndReadBack) {
  CameraMailbox box;
  RecordingCamera cam;
  CaptureThread capture(box, cam);
  auto v = box.request(CameraMailbox::Op::set, "exposure_us", 2500, kGenerous);
  ASSERT_TRUE(v) << v.error().message();
  EXPECT_DOUBLE_EQ(*v, 2500);
  EXPECT_EQ(cam.caller.load(), capture.thread.get_id()) << "the camera was called from another thread";
  v = box.request(CameraMailbox::Op::get, "exposure_us", 0, kGenerous);
  ASSERT_TRUE(v);
  EXPECT_DOUBLE_EQ(*v, 2500);

  auto unknown = box.request(CameraMailbox::Op::set, "gamma", 1, kGenerous);
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code(), Errc::not_found);
  auto range = box.request(CameraMailbox::Op::set, "exposure_us", -5, kGenerous);
  ASSERT_FALSE(range);
  EXPECT_EQ(range.error().code(), Errc::invalid_argument);
  auto refused = box.request(CameraMailbox::Op::set, "locked", 1, kGenerous);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code(), Errc::io);
  EXPECT_NE(refused.error().what().find("refused"), std::string::npos);
  EXPECT_DOUBLE_EQ(cam.exposure, 2500);
  EXPECT_FALSE(box.request(CameraMailbox::Op::set, std::string(100, 'x'), 1, kGenerous));
}

TEST(CameraMailbox, ConcurrentRequestersEachGetTheirOwnAnswer) {
  CameraMailbox box;
  RecordingCamera cam;
  CaptureThread capture(box, cam);
  std::atomic<int> wrong{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < 3; ++c) {
    clients.emplace_back([&, c] {
      for (int i = 0; i < 30; ++i) {
        const double want = c * 1000 + i;
        auto v = box.request(CameraMailbox::Op::set, "exposure_us", want, kGenerous);
        if (!v || *v != want) ++wrong;
      }
    });
  }
  for (auto& t : clients) t.join();
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_EQ(box.served(), 90u);
}

TEST(CameraMailbox, ARequestNobodyTookIsWithdrawnNotAppliedLater) {
  CameraMailbox box;
  RecordingCamera cam;
  auto v = box.request(CameraMailbox::Op::set, "exposure_us", 7, 30'000'000);  // no capture thread serving
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().code(), Errc::timeout);
  EXPECT_NE(v.error().what().find("nothing was changed"), std::string::npos) << v.error().what();
  EXPECT_FALSE(box.serve(cam));
  EXPECT_EQ(cam.calls.load(), 0);
  // The slot is free again.
  CaptureThread capture(box, cam);
  EXPECT_TRUE(box.request(CameraMailbox::Op::set, "exposure_us", 8, kGenerous));
}

TEST(CameraMailbox, UsbEventsAreCollectedOnce) {
  CameraMailbox box;
  EXPECT_EQ(box.take_usb_events(), 0u);
  box.post_usb_event(false);
  box.post_usb_event(true);
  EXPECT_EQ(box.take_usb_events(), CameraMailbox::kArrived | CameraMailbox::kLeft);
  EXPECT_EQ(box.take_usb_events(), 0u);
}

// ---- SIGHUP plan ----

FlatToml flat(const std::string& text) {
  auto f = flatten_toml_text(text, "test.toml");
  EXPECT_TRUE(f) << f.error().message();
  return f ? *f : FlatToml{};
}

TEST(Reload, ChangedKeysAreSortedIntoRuntimeCameraAndRestart) {
  const std::string before =
      "[segment]\nbins = 9\n[search]\ncutoff = 100\n[output]\nport = 47800\n"
      "[threads]\ncapture = { cpu = 0, queue_depth = 2 }\n"
      "[[camera]]\nname = \"colour\"\nexposure_us = 2000\nwidth = 640\n[camera.params]\n\"feature.GainRaw\" = 1\n"
      "[[camera]]\nname = \"range\"\ngain_db = 3\n";
  const std::string after =
      "[segment]\nbins = 12\n[search]\ncutoff = 100\n[output]\nport = 47801\n"
      "[threads]\ncapture = { cpu = 1, queue_depth = 2 }\n"
      "[[camera]]\nname = \"colour\"\nexposure_us = 5000\nwidth = 320\n[camera.params]\n\"feature.GainRaw\" = 4\n"
      "[[camera]]\nname = \"range\"\n";
  config::Config fresh;
  camera::CameraConfig colour, range;
  colour.name = "colour";
  colour.settings.exposure_us = 5000;
  colour.params["feature.GainRaw"] = 4;
  range.name = "range";
  fresh.cameras = {colour, range};
  const ReloadPlan plan = plan_reload(flat(before), flat(after), fresh);
  EXPECT_EQ(plan.runtime, std::vector<std::string>{"segment.bins"});
  ASSERT_EQ(plan.cameras.size(), 2u);
  EXPECT_EQ(plan.cameras[0].key, "camera[0].exposure_us");
  EXPECT_EQ(plan.cameras[0].camera, "colour");
  EXPECT_EQ(plan.cameras[0].parameter, "exposure_us");
  EXPECT_EQ(plan.cameras[0].value, 5000);
  EXPECT_EQ(plan.cameras[1].key, "camera[0].params.feature.GainRaw");
  EXPECT_EQ(plan.cameras[1].parameter, "feature.GainRaw");
  EXPECT_EQ(plan.cameras[1].value, 4);
  // A removed gain cannot be "un-set" on a running camera: restart.
  EXPECT_EQ(plan.restart,
            (std::vector<std::string>{"camera[0].width", "camera[1].gain_db", "output.port", "threads.capture.cpu"}));

  ReloadReport r;
  r.number = 3;
  r.applied = {"segment.bins"};
  r.restart = plan.restart;
  EXPECT_EQ(r.line(),
            "reload 3: applied segment.bins; needs a restart (not applied): camera[0].width, camera[1].gain_db, "
            "output.port, threads.capture.cpu");
  EXPECT_EQ(ReloadReport{}.line(), "reload 0: no changes");
}

TEST(Reload, ACameraThatIsNoLongerTheSameOneNeedsARestart) {
  config::Config fresh;
  camera::CameraConfig c;
  c.name = "other";
  c.settings.exposure_us = 5000;
  fresh.cameras = {c};
  const ReloadPlan plan = plan_reload(flat("[[camera]]\nname = \"colour\"\nexposure_us = 2000\n"),
                                      flat("[[camera]]\nname = \"other\"\nexposure_us = 5000\n"), fresh);
  EXPECT_TRUE(plan.cameras.empty());
  EXPECT_EQ(plan.restart, (std::vector<std::string>{"camera[0].exposure_us", "camera[0].name"}));
}

// ---- USB ----

TEST(UsbWiring, UsbIdDecidesTheWrapping) {
  camera::CameraConfig c;
  c.name = "uvc";
  auto none = usb_match_of(c);
  ASSERT_TRUE(none);
  EXPECT_FALSE(*none);
  c.usb_id = "046d:0825";
  auto vidpid = usb_match_of(c);
  ASSERT_TRUE(vidpid && *vidpid);
  EXPECT_EQ((*vidpid)->vid, 0x046d);
  EXPECT_EQ((*vidpid)->pid, 0x0825);
  c.usb_id = "1-2.3";
  auto port = usb_match_of(c);
  ASSERT_TRUE(port && *port);
  EXPECT_EQ((*port)->bus, 1);
  EXPECT_EQ((*port)->ports, (std::vector<std::uint8_t>{2, 3}));
  c.usb_id = "webcam";
  auto bad = usb_match_of(c);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().what().find("camera \"uvc\""), std::string::npos) << bad.error().what();
  EXPECT_NE(bad.error().what().find("\"webcam\""), std::string::npos) << bad.error().what();
}

TEST(UsbWiring, HotplugRegistrationWithNoDeviceAndTheArrivalSeam) {
  auto usb = UsbWiring::create();
  ASSERT_TRUE(usb) << usb.error().message();
  auto match = camera::usb::parse_usb_id("1d6b:ffff");  // no such device here
  ASSERT_TRUE(match);
  EXPECT_EQ((*usb)->manager().find(*match).error().code(), Errc::not_found);
  CameraMailbox box;
  if ((*usb)->manager().hotplug_supported()) {
    ASSERT_TRUE((*usb)->watch(*match, box, "uvc"));
    EXPECT_EQ((*usb)->watches(), 1u);
  } else {
    EXPECT_EQ((*usb)->watch(*match, box, "uvc").error().code(), Errc::unsupported);
  }
  (*usb)->start();  // the event thread runs with nothing to report
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(box.take_usb_events(), 0u);
  camera::usb::UsbDeviceInfo dev;
  dev.vid = 0x1d6b;
  dev.pid = 0xffff;
  dev.bus = 1;
  dev.ports = {4};
  UsbWiring::on_hotplug(box, "uvc", dev, true);
  EXPECT_EQ(box.take_usb_events(), CameraMailbox::kArrived);
  (*usb)->stop();

  // The wrapper adds the reset rung and passes everything else through.
  RecordingCamera inner;
  auto wrapped = (*usb)->wrap(inner, *match);
  EXPECT_EQ(wrapped->name(), "rec");
  EXPECT_TRUE(wrapped->set_parameter("exposure_us", 42));
  EXPECT_EQ(inner.exposure, 42);
  auto reset = wrapped->recover(camera::RecoveryStep::usb_reset);
  ASSERT_FALSE(reset);  // no device to reset
  EXPECT_EQ(reset.error().code(), Errc::not_found);
  EXPECT_TRUE(wrapped->recover(camera::RecoveryStep::reopen));
  EXPECT_EQ(inner.reopens.load(), 1);
}

// The daemon's pipeline: a usb_id in the config wraps the camera, and an arrival posted through the seam makes
// the camera's own capture thread reopen it.
TEST(UsbWiring, PipelineWrapsAndReopensOnArrival) {
  const std::string demo = RANGESIFT_DEMO_CONFIG_PATH;
  const std::string dir = std::filesystem::path(demo).parent_path().string();
  std::ifstream in(demo);
  std::stringstream buf;
  buf << in.rdbuf();
  std::string text = buf.str();
  text = std::regex_replace(text, std::regex("name = \"colour\"\n"), "name = \"colour\"\nusb_id = \"1d6b:ffff\"\n");
  auto cfg = config::load_text(text, demo, dir, nullptr);
  ASSERT_TRUE(cfg) << cfg.error().message();
  EXPECT_EQ(cfg->cameras[0].usb_id, "1d6b:ffff");
  cfg->daemon.status_socket.clear();
  cfg->output.port = 20000 + ::getpid() % 20000;
  auto p = Pipeline::create(*cfg);
  ASSERT_TRUE(p) << p.error().message();
  EXPECT_TRUE((*p)->usb_wrapped("colour"));
  EXPECT_FALSE((*p)->usb_wrapped("range"));
  ASSERT_TRUE((*p)->start());
  // Removal: the capture thread stops the camera; arrival: it reopens it and frames flow again.
  ASSERT_TRUE((*p)->post_usb_event("colour", false));
  Nanos end = monotonic_ns() + kGenerous;
  while ((*p)->usb_removals("colour") == 0 && monotonic_ns() < end) std::this_thread::sleep_for(10ms);
  EXPECT_EQ((*p)->usb_removals("colour"), 1u);
  EXPECT_EQ((*p)->usb_reopens("colour"), 0u);
  ASSERT_TRUE((*p)->post_usb_event("colour", true));
  end = monotonic_ns() + kGenerous;
  while ((*p)->usb_reopens("colour") == 0 && monotonic_ns() < end) std::this_thread::sleep_for(10ms);
  EXPECT_EQ((*p)->usb_reopens("colour"), 1u);
  EXPECT_EQ((*p)->usb_reopens("range"), 0u);
  EXPECT_EQ((*p)->usb_removals("range"), 0u);
  const auto cycles = [&] {
    for (const auto& v : (*p)->stages())
      if (v.name == "colour") return v.perf.cycles;
    return std::uint64_t{0};
  };
  const std::uint64_t after_reopen = cycles();
  end = monotonic_ns() + kGenerous;
  while (cycles() <= after_reopen + 3 && monotonic_ns() < end) std::this_thread::sleep_for(10ms);
  EXPECT_GT(cycles(), after_reopen + 3) << "no frames after the reopen";
  EXPECT_FALSE((*p)->post_usb_event("nosuch", true));
  // Runtime parameters go the same way: the synthetic camera has none, and says so.
  auto v = (*p)->camera_request("colour", CameraMailbox::Op::set, "exposure_us", 100, kGenerous);
  ASSERT_FALSE(v);
  EXPECT_NE(v.error().what().find("not supported"), std::string::npos) << v.error().what();
  EXPECT_EQ((*p)->camera_request("nosuch", CameraMailbox::Op::get, "exposure_us", 0, kGenerous).error().code(),
            Errc::not_found);
  (*p)->stop();

  // A bad usb_id stops the pipeline from being built, naming the camera.
  cfg->cameras[0].usb_id = "nope";
  auto bad = Pipeline::create(*cfg);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().what().find("camera \"colour\""), std::string::npos) << bad.error().what();
}

}  // namespace
}  // namespace rangesift::daemon
