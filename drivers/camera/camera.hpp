#pragma once
// The one small camera interface every source implements: real drivers (V4L2, Aravis, libusb-managed UVC) and
// the sources that need no hardware (synthetic scene, recording playback). Every blocking call takes a timeout;
// frames land in buffers of the daemon's pool, so the driver's own buffers are requeued at once and nothing
// on the frame path allocates.
#include <cstdint>
#include <string>
#include <string_view>

#include "base/clock.hpp"
#include "base/error.hpp"
#include "base/frame.hpp"
#include "base/pool.hpp"

namespace rangesift::camera {

enum class TriggerMode : std::uint8_t { free_run, software, hardware };

struct Settings {
  std::int32_t width = 0;  // 0 = camera default
  std::int32_t height = 0;
  PixelFormat format = PixelFormat::bgr8;  // what the pipeline wants; the driver converts from the wire format
  double fps = 0;                          // 0 = camera default
  double exposure_us = 0;                  // 0 = auto / leave
  double gain_db = -1;                     // < 0 = leave
  TriggerMode trigger = TriggerMode::free_run;
  Nanos frame_timeout_ns = 0;  // dequeue timeout; 0 = derived from fps and trigger mode by the driver
};

struct Stats {
  std::uint64_t completed = 0;   // frames delivered
  std::uint64_t timeouts = 0;    // dequeue calls that timed out
  std::uint64_t failures = 0;    // corrupt/incomplete frames, I/O errors
  std::uint64_t underruns = 0;   // frames lost because no buffer was free (driver side or our pool)
  std::uint64_t recoveries = 0;  // recovery steps taken
};

// The recovery ladder, in order (the daemon climbs it on repeated timeouts).
enum class RecoveryStep : std::uint8_t { requeue, restart_stream, reopen, usb_reset };
std::string_view to_string(RecoveryStep step) noexcept;

class Camera {
 public:
  virtual ~Camera() = default;
  Camera() = default;
  Camera(const Camera&) = delete;
  Camera& operator=(const Camera&) = delete;

  // A stable name for logs and stats ("colour", "range", or the config's name).
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;

  virtual Status open() = 0;
  virtual Status configure(const Settings& settings) = 0;
  virtual Status start() = 0;
  // Waits up to `timeout_ns` for the next frame and writes it (converted to Settings::format) into a buffer
  // taken from `pool`, with FrameMeta filled (capture time mapped to CLOCK_MONOTONIC). Errc::timeout on
  // timeout, Errc::exhausted if the pool is empty (counted as an underrun).
  virtual Result<PooledBuffer> dequeue(FramePool& pool, Nanos timeout_ns) = 0;
  // One step of the recovery ladder. Unsupported steps return Errc::unsupported (the caller climbs further).
  virtual Status recover(RecoveryStep step) = 0;
  virtual Status stop() = 0;
  [[nodiscard]] virtual Stats stats() const = 0;
  // Runtime sensor parameters ("exposure_us", "gain_db", "integration_time_us", "amplitude_threshold", ...).
  // Errc::not_found for a name the camera does not know, Errc::invalid_argument for a value outside the camera's
  // range (the message gives the range), Errc::io when the camera refused a valid value.
  virtual Status set_parameter(std::string_view name, double value) = 0;
  // Reads a runtime parameter back from the camera (what it really holds after set_parameter()).
  // Drivers that cannot read back answer Errc::unsupported.
  virtual Result<double> get_parameter(std::string_view name) {
    return fail(Errc::unsupported,
                std::string(this->name()) + ": reading \"" + std::string(name) + "\" back is not supported");
  }
};

}  // namespace rangesift::camera
