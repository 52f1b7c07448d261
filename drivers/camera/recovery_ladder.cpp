#include "camera/recovery_ladder.hpp"

#include <numeric>
#include <utility>

#include "base/log.hpp"

namespace rangesift::camera {

RecoveryLadder::RecoveryLadder(std::string camera_name, LadderPolicy policy)
    : name_(std::move(camera_name)), policy_(policy) {
  if (policy_.faults_per_step == 0) policy_.faults_per_step = 1;
  if (policy_.stalled_retry_every == 0) policy_.stalled_retry_every = 1;
}

std::uint64_t RecoveryLadder::total_steps() const noexcept {
  return std::accumulate(taken_.begin(), taken_.end(), std::uint64_t{0});
}

void RecoveryLadder::on_frame() {
  if (consecutive_faults_ > 0) {
    ++recovered_;
    RS_LOG(notice, "camera", "%s: frames resumed after %llu faults (%s)", name_.c_str(),
           static_cast<unsigned long long>(consecutive_faults_), stalled_ ? "was stalled" : "recovered");
  }
  rung_ = 0;
  faults_on_rung_ = 0;
  consecutive_faults_ = 0;
  stalled_ = false;
  logged_ = {};
}

Status RecoveryLadder::apply(Camera& camera, RecoveryStep step, std::string_view reason) {
  const auto i = static_cast<std::size_t>(step);
  if (!logged_[i]) {
    logged_[i] = true;
    RS_LOG(warning, "camera", "%s: recovery step '%.*s' after %llu consecutive faults (last: %.*s)", name_.c_str(),
           static_cast<int>(to_string(step).size()), to_string(step).data(),
           static_cast<unsigned long long>(consecutive_faults_), static_cast<int>(reason.size()), reason.data());
  }
  ++taken_[i];
  return camera.recover(step);
}

RecoveryLadder::Outcome RecoveryLadder::handle_fault(Camera& camera, std::string_view reason) {
  if (consecutive_faults_++ == 0) ++episodes_;
  Outcome out;

  if (stalled_) {
    // Keep knocking: a camera that was unplugged and plugged back in must come back by itself.
    if (++faults_on_rung_ % policy_.stalled_retry_every == 0 && !unsupported_[2]) {
      out.step = RecoveryStep::reopen;
      out.result = apply(camera, RecoveryStep::reopen, reason);
    }
    out.stalled = true;
    return out;
  }

  // The bottom rung is taken on every fault; higher rungs once, when the rung below has had its share of faults.
  bool climb = false;
  if (++faults_on_rung_ > policy_.faults_per_step) {
    climb = true;
  } else if (rung_ > 0) {
    out.stalled = false;
    return out;  // a higher rung was just taken: give it faults_per_step faults to show an effect
  }
  if (climb) {
    ++rung_;
    faults_on_rung_ = 1;
  }
  while (rung_ < kSteps) {
    const auto step = static_cast<RecoveryStep>(rung_);
    if (!unsupported_[rung_]) {
      out.step = step;
      out.result = apply(camera, step, reason);
      if (out.result || out.result.error().code() != Errc::unsupported) return out;
      unsupported_[rung_] = true;
      --taken_[rung_];  // not taken after all
    }
    out.step.reset();
    ++rung_;
  }
  stalled_ = true;
  faults_on_rung_ = 0;
  out.stalled = true;
  out.result = fail(Errc::timeout, name_ + ": every recovery step tried, camera stalled");
  RS_LOG(err, "camera", "%s: stalled: every recovery step tried (last fault: %.*s)", name_.c_str(),
         static_cast<int>(reason.size()), reason.data());
  return out;
}

}  // namespace rangesift::camera
