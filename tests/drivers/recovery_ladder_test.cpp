// The recovery ladder: order of steps, counting, skipping unsupported steps, stalled reporting and resumption.
#include "camera/recovery_ladder.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace rangesift::camera {
namespace {

// A camera that records recovery steps; `unsupported` steps answer Errc::unsupported.
class StepRecorder final : public Camera {
 public:
  std::vector<RecoveryStep> steps;
  std::vector<RecoveryStep> unsupported;
  std::string_view name() const noexcept override { return "rec"; }
  Status open() override { return {}; }
  Status configure(const Settings&) override { return {}; }
  Status start() override { return {}; }
  Result<PooledBuffer> dequeue(FramePool&, Nanos) override { return fail(Errc::timeout, "never"); }
  Status recover(RecoveryStep step) override {
    for (auto u : unsupported)
      if (u == step) return fail(Errc::unsupported, "no");
    steps.push_back(step);
    return {};
  }
  Status stop() override { return {}; }
  Stats stats() const override { return {}; }
  Status set_parameter(std::string_view, double) override { return {}; }
};

TEST(RecoveryLadder, ClimbsInOrderAfterFaultsPerStep) {
  StepRecorder cam;
  RecoveryLadder ladder("rec", {.faults_per_step = 2, .stalled_retry_every = 2});
  std::vector<bool> stalled;
  for (int i = 0; i < 9; ++i) stalled.push_back(ladder.handle_fault(cam, "timeout").stalled);
  using S = RecoveryStep;
  // faults 1,2: requeue; 3: restart; 5: reopen; 7: usb reset; 9: stalled.
  EXPECT_EQ(cam.steps, (std::vector<S>{S::requeue, S::requeue, S::restart_stream, S::reopen, S::usb_reset}));
  EXPECT_FALSE(stalled[7]);
  EXPECT_TRUE(stalled[8]);
  EXPECT_TRUE(ladder.stalled());
  EXPECT_EQ(ladder.steps_taken(S::requeue), 2u);
  EXPECT_EQ(ladder.steps_taken(S::usb_reset), 1u);
  EXPECT_EQ(ladder.total_steps(), 5u);
  EXPECT_EQ(ladder.episodes(), 1u);
}

TEST(RecoveryLadder, SkipsUnsupportedStepsAtOnce) {
  StepRecorder cam;
  cam.unsupported = {RecoveryStep::usb_reset};
  RecoveryLadder ladder("rec", {.faults_per_step = 1, .stalled_retry_every = 1});
  for (int i = 0; i < 4; ++i) (void)ladder.handle_fault(cam, "timeout");
  using S = RecoveryStep;
  // 1: requeue, 2: restart, 3: reopen, 4: usb reset unsupported -> stalled in the same fault.
  EXPECT_EQ(cam.steps, (std::vector<S>{S::requeue, S::restart_stream, S::reopen}));
  EXPECT_TRUE(ladder.stalled());
  EXPECT_EQ(ladder.steps_taken(S::usb_reset), 0u);
}

TEST(RecoveryLadder, StalledCameraKeepsRetryingReopenAndResumes) {
  StepRecorder cam;
  cam.unsupported = {RecoveryStep::usb_reset};
  RecoveryLadder ladder("rec", {.faults_per_step = 1, .stalled_retry_every = 2});
  for (int i = 0; i < 4; ++i) (void)ladder.handle_fault(cam, "timeout");
  ASSERT_TRUE(ladder.stalled());
  cam.steps.clear();
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ladder.handle_fault(cam, "timeout").stalled);
  EXPECT_EQ(cam.steps, (std::vector<RecoveryStep>{RecoveryStep::reopen, RecoveryStep::reopen}));

  ladder.on_frame();
  EXPECT_FALSE(ladder.stalled());
  EXPECT_EQ(ladder.recovered_episodes(), 1u);
  cam.steps.clear();
  (void)ladder.handle_fault(cam, "timeout");
  EXPECT_EQ(cam.steps, (std::vector<RecoveryStep>{RecoveryStep::requeue}));  // back at the bottom rung
  EXPECT_EQ(ladder.episodes(), 2u);
}

TEST(RecoveryLadder, AFrameBetweenFaultsResetsTheClimb) {
  StepRecorder cam;
  RecoveryLadder ladder("rec", {.faults_per_step = 2});
  for (int i = 0; i < 10; ++i) {
    (void)ladder.handle_fault(cam, "timeout");
    ladder.on_frame();
  }
  EXPECT_EQ(cam.steps.size(), 10u);
  for (auto s : cam.steps) EXPECT_EQ(s, RecoveryStep::requeue);
}

}  // namespace
}  // namespace rangesift::camera
