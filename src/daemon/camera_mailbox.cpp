#include "daemon/camera_mailbox.hpp"

#include <time.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "base/log.hpp"

namespace rangesift::daemon {
namespace {

void nap() noexcept {
  const timespec ts{0, 1'000'000};  // 1 ms: requests are rare, the capture thread answers within a frame
  ::nanosleep(&ts, nullptr);
}

}  // namespace

Result<double> CameraMailbox::request(Op op, std::string_view key, double value, Nanos timeout_ns) {
  if (key.empty() || key.size() > kMaxKey)
    return fail(Errc::invalid_argument, "parameter name \"" + std::string(key) + "\": empty or longer than " +
                                            std::to_string(kMaxKey) + " characters");
  const Nanos deadline = monotonic_ns() + timeout_ns;
  // Claim the slot (another request for this camera may be in flight).
  for (std::uint32_t expected = kEmpty; !state_.compare_exchange_weak(expected, kFilling, std::memory_order_acquire);
       expected = kEmpty) {
    if (monotonic_ns() > deadline) return fail(Errc::busy, "another request for this camera is still in progress");
    nap();
  }
  op_ = op;
  std::memcpy(key_.data(), key.data(), key.size());
  key_len_ = key.size();
  value_ = value;
  state_.store(kPosted, std::memory_order_release);

  for (;;) {
    std::uint32_t s = state_.load(std::memory_order_acquire);
    if (s == kDone) break;
    if (monotonic_ns() > deadline) {
      std::uint32_t expected = kPosted;
      if (state_.compare_exchange_strong(expected, kEmpty, std::memory_order_acq_rel))
        return fail(Errc::timeout, "the camera's capture thread did not take the request within " +
                                       std::to_string(static_cast<long long>(ns_to_ms(timeout_ns))) +
                                       " ms (it is busy recovering the camera?); nothing was changed");
      expected = kApplying;
      if (state_.compare_exchange_strong(expected, kAbandoned, std::memory_order_acq_rel))
        return fail(Errc::timeout, "the camera did not answer within " +
                                       std::to_string(static_cast<long long>(ns_to_ms(timeout_ns))) +
                                       " ms; the request may still take effect");
      continue;  // it became kDone in between
    }
    nap();
  }
  Result<double> out = status_ ? Result<double>(answer_) : Result<double>(std::unexpected(status_.error()));
  status_ = {};
  state_.store(kEmpty, std::memory_order_release);
  return out;
}

void CameraMailbox::post_usb_event(bool arrived) noexcept {
  usb_events_.fetch_or(arrived ? kArrived : kLeft, std::memory_order_acq_rel);
}

bool CameraMailbox::serve(camera::Camera& cam) {
  if (state_.load(std::memory_order_acquire) != kPosted) return false;
  std::uint32_t expected = kPosted;
  if (!state_.compare_exchange_strong(expected, kApplying, std::memory_order_acq_rel)) return false;  // withdrawn
  const std::string_view key(key_.data(), key_len_);
  Status st;
  double answer = std::numeric_limits<double>::quiet_NaN();
  if (op_ == Op::set) st = cam.set_parameter(key, value_);
  if (st) {
    auto back = cam.get_parameter(key);
    if (back) {
      answer = *back;
    } else if (op_ == Op::get) {
      st = std::unexpected(back.error());  // after a set, the value was applied: the answer is only "no read-back"
    }
  }
  status_ = std::move(st);
  answer_ = answer;
  served_.fetch_add(1, std::memory_order_relaxed);
  expected = kApplying;
  if (!state_.compare_exchange_strong(expected, kDone, std::memory_order_acq_rel)) {
    // The requester gave up while the camera was busy: nobody collects this answer.
    RS_LOG(warning, "camera", "%s: late answer to %s %.*s discarded (%s)", std::string(cam.name()).c_str(),
           op_ == Op::set ? "set" : "get", static_cast<int>(key.size()), key.data(),
           status_ ? "applied" : status_.error().message().c_str());
    status_ = {};
    state_.store(kEmpty, std::memory_order_release);
  }
  return true;
}

}  // namespace rangesift::daemon
