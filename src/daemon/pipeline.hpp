#pragma once
// The product: every stage on its own thread, wired with the foundation's rings, buffers from pools sized at
// start-up. The stages themselves (Fuser, Segmenter, Rescaler, Sifter, Searcher) know nothing of threads; this
// class owns the threads, the queues and the pools, and answers the watchdog and the status socket.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "base/error.hpp"
#include "config/config.hpp"
#include "daemon/camera_mailbox.hpp"
#include "daemon/stage_health.hpp"
#include "daemon/tap.hpp"

namespace rangesift::daemon {

struct Accuracy {
  std::uint64_t segments = 0;  // results whose ground truth was known (synthetic source)
  std::uint64_t right = 0;     // labelled with the object really there (or "none" where none was)
  std::uint64_t objects = 0;   // results whose ground truth is an object
  std::uint64_t objects_right = 0;
};

// [offload] remote (all 0 when local): workers live now; segments sent (re-sends included), answered by a worker,
// re-sent after a lost worker or a missed deadline, done on board by the offload stage, answers dropped as already
// answered, sends DDS refused.
struct OffloadTotals {
  std::uint64_t workers = 0, sent = 0, results = 0, resent = 0, local = 0, duplicates = 0, send_failures = 0;
};

struct PipelineTotals {
  std::uint64_t results = 0, send_failures = 0, segment_drops = 0;
  std::uint64_t dds_published = 0, dds_failures = 0;  // [dds] output (0 when disabled)
  OffloadTotals offload;
  Percentiles latency;  // capture -> publish, ns
  Accuracy accuracy;
  std::uint32_t params_generation = 0;
  std::uint64_t sift_growths = 0;    // SIFT jobs that outgrew the workers' start-up reservation (0 when it fits)
  std::uint64_t sift_too_small = 0;  // segments under SIFT's minimum side (sift::kMinImageSide): no features
};

class Pipeline {
 public:
  // Builds cameras, pools, rings and stages; starts nothing. `tap` may be null (no-op).
  static Result<std::unique_ptr<Pipeline>> create(const config::Config& config, Tap* tap = nullptr);
  ~Pipeline();

  Status start();
  // Requests stop, wakes every queue, joins every thread. Idempotent.
  void stop() noexcept;

  // Every stage has run at least once and every camera has delivered a frame.
  [[nodiscard]] bool all_running() const noexcept;
  // Names of the stages that have not yet run (for the start-up hang message).
  [[nodiscard]] std::string not_running() const;

  // SIGHUP: new runtime parameters, picked up by each stage at its next cycle.
  Status apply(const config::RuntimeParams& params);
  [[nodiscard]] config::RuntimeParams params() const;

  [[nodiscard]] std::vector<StageView> stages() const;
  [[nodiscard]] PipelineTotals totals() const;

  // Runtime camera parameters (`rangesift camera set/get`, SIGHUP): handed to the camera's capture thread, which
  // applies it between frames; the answer is the value read back from the camera (NaN if it cannot read back).
  // Errc::not_found for an unknown camera; the camera's own error otherwise (unknown key, out of range, refused).
  Result<double> camera_request(std::string_view camera, CameraMailbox::Op op, std::string_view key, double value,
                                Nanos timeout_ns);
  [[nodiscard]] std::vector<std::string> camera_names() const;
  // USB hotplug seam: what the hotplug callback posts for a camera (its capture thread stops it on removal and
  // reopens it on arrival).
  Status post_usb_event(std::string_view camera, bool arrived);
  // The camera is behind the USB reset rung (it has a usb_id).
  [[nodiscard]] bool usb_wrapped(std::string_view camera) const;
  // Reopens the capture thread did after a USB arrival (tests, diagnostics).
  [[nodiscard]] std::uint64_t usb_reopens(std::string_view camera) const;
  // Stops the capture thread did after a USB removal.
  [[nodiscard]] std::uint64_t usb_removals(std::string_view camera) const;

  // Diagnostics/test hook: a synthetic camera stops delivering for `duration_ns` (see SyntheticCamera::stall).
  Status stall_camera(std::string_view camera, Nanos duration_ns);

  struct Impl;

 private:
  explicit Pipeline(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rangesift::daemon
