#pragma once
// Hands requests for a camera (set or read a runtime parameter, reopen after a USB arrival) from other threads
// (the control socket, SIGHUP, the USB hotplug thread) to the camera's own capture thread, which is then the only
// thread that ever calls the camera: no camera call races a dequeue.
//
// One request slot per camera, claimed by a requester with a compare-and-swap; the capture thread polls it between
// frames (one acquire load when idle: nothing locked, nothing allocated on the frame path). The requester waits
// for the answer with a bounded, generous wait; one that gives up before the capture thread took the request
// withdraws it, one that gives up while it is being applied leaves the late answer to be discarded.
#include <array>
#include <atomic>
#include <cstdint>
#include <string_view>

#include "base/clock.hpp"
#include "base/error.hpp"
#include "camera/camera.hpp"

namespace rangesift::daemon {

class CameraMailbox {
 public:
  enum class Op : std::uint8_t { set, get };
  static constexpr std::size_t kMaxKey = 63;

  // Requester side (any thread). `set` applies the value, then reads it back when the camera can (the answer is
  // the value the camera holds, or NaN if it cannot read back); `get` only reads. Errc::timeout if the capture
  // thread did not take the request within `timeout_ns` (it is then withdrawn, never applied later).
  Result<double> request(Op op, std::string_view key, double value, Nanos timeout_ns);

  // Hotplug side (any thread, never waits): the camera's USB device arrived (reopen it) or left.
  void post_usb_event(bool arrived) noexcept;

  // Capture side. Serves a waiting request on `cam`, if any; true if one was served.
  bool serve(camera::Camera& cam);
  // Capture side. The pending USB events since the last call (bit 0: arrived, bit 1: left).
  static constexpr unsigned kArrived = 1, kLeft = 2;
  unsigned take_usb_events() noexcept { return usb_events_.exchange(0, std::memory_order_acq_rel); }

  [[nodiscard]] std::uint64_t served() const noexcept { return served_.load(std::memory_order_relaxed); }

 private:
  enum State : std::uint32_t { kEmpty, kFilling, kPosted, kApplying, kDone, kAbandoned };
  std::atomic<std::uint32_t> state_{kEmpty};
  // The slot, owned by whoever moved the state last (requester while kFilling/kDone, capture thread while
  // kApplying); the state's release/acquire pairs publish it.
  Op op_ = Op::get;
  std::array<char, kMaxKey + 1> key_{};
  std::size_t key_len_ = 0;
  double value_ = 0;
  Status status_;
  double answer_ = 0;

  std::atomic<unsigned> usb_events_{0};
  std::atomic<std::uint64_t> served_{0};
};

}  // namespace rangesift::daemon
