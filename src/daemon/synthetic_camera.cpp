#include "daemon/synthetic_camera.hpp"

#include <algorithm>
#include <thread>

namespace rangesift::daemon {

SyntheticCamera::SyntheticCamera(camera::CameraConfig config, std::shared_ptr<const Scene> scene)
    : config_(std::move(config)), scene_(std::move(scene)), rng_(static_cast<std::uint32_t>(std::hash<std::string>{}(config_.name))) {
  const auto& s = config_.settings;
  k_ = Intrinsics::from_hfov(s.width, s.height, param("hfov_deg", 60));
  period_ns_ = static_cast<Nanos>(1e9 / (s.fps > 0 ? s.fps : 30));
  jitter_ns_ = static_cast<Nanos>(param("jitter_ms", 1) * 1e6);
  latency_ns_ = static_cast<Nanos>(param("latency_ms", 5) * 1e6);
  range_.unit_mm = config_.range_unit_mm;
  range_.invalid_high = config_.range_invalid_high;
  range_.max_range_mm = param("max_range_mm", 7500);
  range_.noise_fraction = param("noise_fraction", 0.005);
  range_.dropout_fraction = param("dropout_fraction", 0.01);
  colour_noise_ = param("colour_noise", 2);
}

double SyntheticCamera::param(const char* key, double fallback) const {
  auto it = config_.params.find(key);
  return it == config_.params.end() ? fallback : it->second;
}

std::size_t SyntheticCamera::frame_bytes() const noexcept {
  return static_cast<std::size_t>(k_.width) * k_.height * (config_.role == camera::Role::range ? 2 : 3);
}

Status SyntheticCamera::open() { return {}; }

Status SyntheticCamera::configure(const camera::Settings& settings) {
  if (settings.width != k_.width || settings.height != k_.height) {
    return fail(Errc::unsupported, config_.name + ": a synthetic camera's size is fixed by its config");
  }
  return {};
}

Status SyntheticCamera::start() {
  // Independent clocks: each camera starts at its own offset and keeps its own period.
  next_ns_ = monotonic_ns() + static_cast<Nanos>(param("clock_offset_ms", 0) * 1e6) + period_ns_;
  streaming_ = true;
  return {};
}

Status SyntheticCamera::stop() {
  streaming_ = false;
  return {};
}

void SyntheticCamera::stall(Nanos duration_ns) noexcept {
  stall_until_ns_.store(monotonic_ns() + duration_ns, std::memory_order_relaxed);
  stalled_.store(true, std::memory_order_release);
}

Result<PooledBuffer> SyntheticCamera::dequeue(FramePool& pool, Nanos timeout_ns) {
  const Nanos now = monotonic_ns();
  const Nanos deadline = now + timeout_ns;
  if (!streaming_ || stalled_.load(std::memory_order_acquire)) {
    sleep_until_ns(deadline);
    timeouts_.fetch_add(1, std::memory_order_relaxed);
    return fail(Errc::timeout, config_.name + ": no frame within the timeout");
  }
  // A frame is exposed at next_ns_ and handed over latency_ns_ later.
  const Nanos ready = next_ns_ + latency_ns_;
  if (ready > deadline) {
    sleep_until_ns(deadline);
    timeouts_.fetch_add(1, std::memory_order_relaxed);
    return fail(Errc::timeout, config_.name + ": no frame within the timeout");
  }
  sleep_until_ns(ready);
  const Nanos t_capture = next_ns_;
  std::uniform_int_distribution<Nanos> jitter(-jitter_ns_, jitter_ns_);
  next_ns_ += period_ns_ + (jitter_ns_ > 0 ? jitter(rng_) : 0);
  if (next_ns_ + latency_ns_ < monotonic_ns() - period_ns_) next_ns_ = monotonic_ns();  // fell behind: skip, no burst

  auto buf = PooledBuffer::acquire(pool);
  if (!buf) {
    underruns_.fetch_add(1, std::memory_order_relaxed);
    return fail(Errc::exhausted, config_.name + ": frame pool " + pool.name() + " empty");
  }
  FrameMeta& m = buf->meta();
  m.camera_id = 0;
  m.frame_id = ++frame_id_;
  m.t_capture_ns = t_capture;
  m.width = k_.width;
  m.height = k_.height;
  m.status = FrameStatus::ok;
  const auto seed = static_cast<std::uint32_t>(frame_id_ * 2654435761u) ^ static_cast<std::uint32_t>(rng_());
  if (config_.role == camera::Role::range) {
    m.format = PixelFormat::range_u16;
    m.stride = k_.width * 2;
    m.range_unit_mm = static_cast<float>(config_.range_unit_mm);
    m.range_invalid_high = config_.range_invalid_high;
    cv::Mat out(k_.height, k_.width, CV_16UC1, buf->data().data(), static_cast<std::size_t>(m.stride));
    scene_->render_range(t_capture, k_, range_, seed, out);
  } else {
    m.format = PixelFormat::bgr8;
    m.stride = k_.width * 3;
    cv::Mat out(k_.height, k_.width, CV_8UC3, buf->data().data(), static_cast<std::size_t>(m.stride));
    scene_->render_colour(t_capture, k_, colour_noise_, seed, out);
  }
  m.t_dequeue_ns = monotonic_ns();
  completed_.fetch_add(1, std::memory_order_relaxed);
  return std::move(*buf);
}

Status SyntheticCamera::recover(camera::RecoveryStep step) {
  recoveries_.fetch_add(1, std::memory_order_relaxed);
  if (step != camera::RecoveryStep::reopen) {
    return fail(Errc::unsupported, config_.name + ": " + std::string(camera::to_string(step)) + " not supported");
  }
  if (stalled_.load(std::memory_order_acquire)) {
    if (monotonic_ns() < stall_until_ns_.load(std::memory_order_relaxed)) {
      return fail(Errc::io, config_.name + ": reopen failed (camera not responding)");
    }
    stalled_.store(false, std::memory_order_release);
  }
  next_ns_ = monotonic_ns() + period_ns_;
  streaming_ = true;
  return {};
}

camera::Stats SyntheticCamera::stats() const {
  camera::Stats s;
  s.completed = completed_.load(std::memory_order_relaxed);
  s.timeouts = timeouts_.load(std::memory_order_relaxed);
  s.underruns = underruns_.load(std::memory_order_relaxed);
  s.recoveries = recoveries_.load(std::memory_order_relaxed);
  return s;
}

Status SyntheticCamera::set_parameter(std::string_view name, double /*value*/) {
  return fail(Errc::unsupported, config_.name + ": parameter \"" + std::string(name) + "\" not supported by synthetic");
}

}  // namespace rangesift::daemon
