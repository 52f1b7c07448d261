// libusb: what a machine without USB cameras can check for real (init, hotplug capability, an empty or
// camera-free device list, not-found errors), plus the id parser, the reset rate limiter and the reset decorator.
#include <gtest/gtest.h>

#include "usb/usb_manager.hpp"
#include "usb/usb_reset_camera.hpp"

namespace rangesift::camera::usb {
namespace {

TEST(UsbId, ParsesVidPidAndPortPaths) {
  auto a = parse_usb_id("046d:0825");
  ASSERT_TRUE(a);
  EXPECT_EQ(*a->vid, 0x046d);
  EXPECT_EQ(*a->pid, 0x0825);
  EXPECT_EQ(a->to_string(), "046d:0825");
  auto b = parse_usb_id("1-2.3");
  ASSERT_TRUE(b);
  EXPECT_EQ(*b->bus, 1);
  EXPECT_EQ(b->ports, (std::vector<std::uint8_t>{2, 3}));
  EXPECT_EQ(b->to_string(), "1-2.3");
  for (const char* bad : {"", "046d", "xyz:0825", "046d:12345", "1-", "1-2..3", "a-1"}) {
    auto r = parse_usb_id(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_NE(r.error().what().find(std::string("\"") + bad + "\""), std::string::npos);
  }
}

TEST(UsbId, MatchesByIdOrByPort) {
  UsbDeviceInfo d{.vid = 0x046d, .pid = 0x0825, .bus = 1, .address = 5, .ports = {2, 3}};
  EXPECT_TRUE(d.matches(*parse_usb_id("046d:0825")));
  EXPECT_FALSE(d.matches(*parse_usb_id("046d:0826")));
  EXPECT_TRUE(d.matches(*parse_usb_id("1-2.3")));
  EXPECT_FALSE(d.matches(*parse_usb_id("1-2")));
  EXPECT_FALSE(d.matches(UsbMatch{}));  // an empty match matches nothing
}

TEST(ResetLimiter, SpacesAndCapsResets) {
  ResetLimiter lim(ms_to_ns(1000), ms_to_ns(10000), 2);
  EXPECT_TRUE(lim.allow(0));
  EXPECT_FALSE(lim.allow(ms_to_ns(500)));  // too soon
  EXPECT_TRUE(lim.allow(ms_to_ns(1500)));
  EXPECT_FALSE(lim.allow(ms_to_ns(5000)));  // burst of 2 per 10 s used up
  EXPECT_TRUE(lim.allow(ms_to_ns(10000)));  // new window
  EXPECT_EQ(lim.refused(), 2u);
}

TEST(UsbManager, InitHotplugAndDeviceList) {
  auto m = UsbManager::create();
  ASSERT_TRUE(m) << m.error().message();
  auto devices = (*m)->list();
  ASSERT_TRUE(devices) << devices.error().message();
  std::printf("hotplug %s, %zu USB devices\n", (*m)->hotplug_supported() ? "supported" : "unsupported",
              devices->size());
  // An id no real device has: a clear not-found naming it.
  auto none = (*m)->find(*parse_usb_id("ffff:fffe"));
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code(), Errc::not_found);
  EXPECT_NE(none.error().what().find("ffff:fffe"), std::string::npos);
  EXPECT_EQ((*m)->reset(*parse_usb_id("ffff:fffe")).error().code(), Errc::not_found);

  if ((*m)->hotplug_supported()) {
    int calls = 0;
    auto h = (*m)->watch(*parse_usb_id("ffff:fffe"), [&](const UsbDeviceInfo&, bool) { ++calls; });
    ASSERT_TRUE(h) << h.error().message();
    EXPECT_TRUE((*m)->handle_events(ms_to_ns(10)));
    EXPECT_EQ(calls, 0);  // nothing arrives or leaves here
    (*m)->unwatch(*h);
  } else {
    EXPECT_EQ((*m)->watch(*parse_usb_id("ffff:fffe"), nullptr).error().code(), Errc::unsupported);
  }
}

class Recorder final : public Camera {
 public:
  std::vector<RecoveryStep> steps;
  std::string_view name() const noexcept override { return "cam"; }
  Status open() override { return {}; }
  Status configure(const Settings&) override { return {}; }
  Status start() override { return {}; }
  Result<PooledBuffer> dequeue(FramePool&, Nanos) override { return fail(Errc::timeout, "t"); }
  Status recover(RecoveryStep s) override {
    steps.push_back(s);
    return s == RecoveryStep::usb_reset ? Status(fail(Errc::unsupported, "no")) : Status{};
  }
  Status stop() override { return {}; }
  Stats stats() const override { return {}; }
  Status set_parameter(std::string_view, double) override { return {}; }
};

TEST(UsbResetCamera, PassesOtherStepsThroughAndResetsOnlyAPresentDevice) {
  auto m = UsbManager::create();
  ASSERT_TRUE(m);
  Recorder inner;
  UsbResetCamera cam(inner, **m, *parse_usb_id("ffff:fffe"));
  EXPECT_TRUE(cam.recover(RecoveryStep::restart_stream));
  auto r = cam.recover(RecoveryStep::usb_reset);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), Errc::not_found);  // the device is not there: no reopen either
  EXPECT_EQ(inner.steps, (std::vector<RecoveryStep>{RecoveryStep::restart_stream}));
  EXPECT_EQ(cam.name(), "cam");
}

}  // namespace
}  // namespace rangesift::camera::usb
