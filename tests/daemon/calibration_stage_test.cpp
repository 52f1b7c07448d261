// The daemon's segment stage takes its projection from the config's [calibration]: the demo pipeline runs in-process
// with stationary posters, once without a calibration (co-located cameras) and once with a pinhole calibration whose
// only difference is a 100 mm baseline. By similar triangles every colour box must then move right by
// fx_colour * 100 mm / range, while the segments (ranges, heights) stay the same.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

#include "config/config.hpp"
#include "daemon/pipeline.hpp"
#include "daemon/scene.hpp"
#include "daemon/tap.hpp"

namespace rangesift::daemon {
namespace {

class SegmentRecorder : public Tap {
 public:
  void on_segments(std::span<const TapSegment> segments) noexcept override {
    std::lock_guard lock(mu_);
    if (frames_++ < 5) return;  // warm-up frames
    segments_.insert(segments_.end(), segments.begin(), segments.end());
  }
  std::vector<TapSegment> take() {
    std::lock_guard lock(mu_);
    return segments_;
  }

 private:
  std::mutex mu_;
  int frames_ = 0;
  std::vector<TapSegment> segments_;
};

config::Config demo_config(int port_offset) {
  auto cfg = config::load_file(RANGESIFT_DEMO_CONFIG_PATH, nullptr);
  EXPECT_TRUE(cfg) << cfg.error().message();
  cfg->daemon.status_socket.clear();
  cfg->output.port = 20000 + (::getpid() + port_offset) % 20000;
  for (auto& o : cfg->scene.objects) o.period_s = 0;  // stationary at near_mm: the same boxes every frame
  return *cfg;
}

std::vector<TapSegment> run_segments(const config::Config& cfg) {
  SegmentRecorder recorder;
  auto p = Pipeline::create(cfg, &recorder);
  EXPECT_TRUE(p) << p.error().message();
  if (!p) return {};
  EXPECT_TRUE((*p)->start());
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  (*p)->stop();
  return recorder.take();
}

double centre_x(const TapSegment& s) { return s.x + 0.5 * s.width; }
double centre_y(const TapSegment& s) { return s.y + 0.5 * s.height; }

TEST(SegmentStageCalibration, PinholeBaselineShiftsTheColourBoxes) {
  const config::Config colocated = demo_config(0);
  config::Config pinhole = demo_config(1);
  const auto& colour_cam = pinhole.cameras[0].role == camera::Role::colour ? pinhole.cameras[0] : pinhole.cameras[1];
  const auto& range_cam = pinhole.cameras[0].role == camera::Role::range ? pinhole.cameras[0] : pinhole.cameras[1];
  // The synthetic cameras' own pinhole models (camera.params.hfov_deg = 60 in the demo).
  const Intrinsics kc = Intrinsics::from_hfov(colour_cam.settings.width, colour_cam.settings.height, 60);
  const Intrinsics kr = Intrinsics::from_hfov(range_cam.settings.width, range_cam.settings.height, 60);
  auto& cal = pinhole.calibration;
  cal.mode = config::CalibrationMode::pinhole;
  // The generator's pixel centres sit at (i + 0.5); the segment library's pinhole model at integer indices.
  cal.range = {kr.fx, kr.fy, kr.cx - 0.5, kr.cy - 0.5, kr.width, kr.height};
  cal.colour = {kc.fx, kc.fy, kc.cx - 0.5, kc.cy - 0.5, kc.width, kc.height};
  constexpr double kBaselineMm = 100;
  cal.translation_mm = {kBaselineMm, 0, 0};

  const auto base = run_segments(colocated);
  const auto shifted = run_segments(pinhole);
  ASSERT_GE(base.size(), 20u);
  ASSERT_GE(shifted.size(), 20u);

  // Pair each pinhole segment with the co-located one of the same poster (closest in range and vertical position).
  std::vector<double> errors, shifts;
  for (const TapSegment& s : shifted) {
    const TapSegment* best = nullptr;
    double best_d = 1e300;
    for (const TapSegment& b : base) {
      const double d = std::abs(b.range_mm - s.range_mm) + std::abs(centre_y(b) - centre_y(s)) * 10 +
                       std::abs(centre_x(b) + kc.fx * kBaselineMm / b.range_mm - centre_x(s));
      if (d < best_d) {
        best_d = d;
        best = &b;
      }
    }
    ASSERT_NE(best, nullptr);
    // Posters clipped by the image border shift less; compare only boxes well inside.
    if (s.x <= 2 || s.x + s.width >= kc.width - 2 || best->x <= 2 || best->x + best->width >= kc.width - 2) continue;
    const double expected = kc.fx * kBaselineMm / s.range_mm;
    const double dx = centre_x(s) - centre_x(*best);
    shifts.push_back(dx);
    errors.push_back(std::abs(dx - expected));
    EXPECT_NEAR(s.height, best->height, 0.1 * best->height + 3);
  }
  ASSERT_GE(errors.size(), 10u);
  std::sort(errors.begin(), errors.end());
  std::sort(shifts.begin(), shifts.end());
  const double median_shift = shifts[shifts.size() / 2];
  std::printf("[ shift ] %zu segment pairs: median shift %.1f px, median error against fx*t/z %.2f px\n", shifts.size(),
              median_shift, errors[errors.size() / 2]);
  // Posters at 2 m: ~28 colour pixels. Without the calibration being used the shift would be 0.
  EXPECT_GT(median_shift, 15.0);
  EXPECT_LT(errors[errors.size() / 2], 4.0) << "median shift " << median_shift;
}

TEST(SegmentStageCalibration, BadCalibrationFailsStartUp) {
  config::Config cfg = demo_config(2);
  cfg.calibration.mode = config::CalibrationMode::pinhole;
  cfg.calibration.range = {150, 150, 88, 72, 320, 240};  // not the range camera's 176x144
  cfg.calibration.colour = {554, 554, 320, 240, 640, 480};
  auto p = Pipeline::create(cfg);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message().find("range intrinsics are for 320x240"), std::string::npos) << p.error().message();
}

}  // namespace
}  // namespace rangesift::daemon
