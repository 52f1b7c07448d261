#pragma once
// The recovery ladder every driver shares: timeout -> requeue; repeated timeouts -> restart the stream; still dead ->
// reopen the device; still dead -> USB port reset (where the camera has one); then the camera is reported stalled to
// the watchdog, and the ladder keeps retrying a reopen so a camera that comes back resumes without a daemon restart.
// Plain logic with counters: it knows nothing of threads; the capture loop calls on_frame()/handle_fault().
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "base/error.hpp"
#include "camera/camera.hpp"

namespace rangesift::camera {

struct LadderPolicy {
  std::uint32_t faults_per_step = 3;      // consecutive faults on one rung before climbing to the next
  std::uint32_t stalled_retry_every = 3;  // once stalled: retry a reopen every this many faults
};

class RecoveryLadder {
 public:
  static constexpr std::size_t kSteps = 4;

  struct Outcome {
    std::optional<RecoveryStep> step;  // the step taken (none if the camera is stalled and this fault only counted)
    Status result;                     // what the step returned
    bool stalled = false;              // every rung tried without a frame: the watchdog should hear about it
  };

  explicit RecoveryLadder(std::string camera_name, LadderPolicy policy = {});

  // A good frame arrived: the episode (if any) ends and the ladder goes back to the bottom rung.
  void on_frame();
  // A fault (timeout, failed frame, I/O error): decides the step for this fault and applies it to `camera`.
  // A step the camera does not support (Errc::unsupported) is skipped and the next rung tried at once.
  Outcome handle_fault(Camera& camera, std::string_view reason);

  [[nodiscard]] bool stalled() const noexcept { return stalled_; }
  [[nodiscard]] bool in_episode() const noexcept { return consecutive_faults_ > 0; }
  [[nodiscard]] std::uint64_t steps_taken(RecoveryStep step) const noexcept {
    return taken_[static_cast<std::size_t>(step)];
  }
  [[nodiscard]] std::uint64_t total_steps() const noexcept;
  [[nodiscard]] std::uint64_t episodes() const noexcept { return episodes_; }
  [[nodiscard]] std::uint64_t recovered_episodes() const noexcept { return recovered_; }
  [[nodiscard]] std::uint64_t consecutive_faults() const noexcept { return consecutive_faults_; }

 private:
  Status apply(Camera& camera, RecoveryStep step, std::string_view reason);

  std::string name_;
  LadderPolicy policy_;
  std::size_t rung_ = 0;  // index into the ladder; kSteps = stalled
  std::uint32_t faults_on_rung_ = 0;
  std::uint64_t consecutive_faults_ = 0;
  bool stalled_ = false;
  std::array<bool, kSteps> logged_{};       // each step logged once per episode
  std::array<bool, kSteps> unsupported_{};  // learnt once per camera: never retried
  std::array<std::uint64_t, kSteps> taken_{};
  std::uint64_t episodes_ = 0;
  std::uint64_t recovered_ = 0;
};

}  // namespace rangesift::camera
