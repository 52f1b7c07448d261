#pragma once
// GenICam cameras through Aravis 0.8: GigE Vision, USB3 Vision and the in-process "Fake" interface, including
// time-of-flight range cameras that send Coord3D_C16 (or Mono16) scaled by Scan3dCoordinateScale/Offset.
// Aravis' own buffers are a fixed ring pushed to the stream at start; each dequeue pops one with a timeout,
// converts it into a pool buffer and pushes it straight back, so Aravis never runs dry because we hold frames.
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "camera/camera.hpp"
#include "camera/camera_config.hpp"
#include "camera/convert.hpp"

struct _ArvCamera;  // Aravis' type, kept out of this header (no GLib in users of the driver)

namespace rangesift::camera::aravis {

// Aravis' stream counters, as exported into Stats and logged.
struct AravisStatistics {
  std::uint64_t completed = 0;
  std::uint64_t failures = 0;
  std::uint64_t underruns = 0;  // Aravis had no free buffer for an arriving frame
};

class AravisCamera final : public Camera {
 public:
  explicit AravisCamera(CameraConfig config);
  ~AravisCamera() override;

  [[nodiscard]] std::string_view name() const noexcept override { return config_.name; }
  Status open() override;
  Status configure(const Settings& settings) override;
  Status start() override;
  Result<PooledBuffer> dequeue(FramePool& pool, Nanos timeout_ns) override;
  Status recover(RecoveryStep step) override;
  Status stop() override;
  [[nodiscard]] Stats stats() const override;
  Status set_parameter(std::string_view name, double value) override;
  Result<double> get_parameter(std::string_view name) override;

  // The timeout derived for the current settings and trigger mode (after configure()).
  [[nodiscard]] Nanos frame_timeout_ns() const noexcept;
  [[nodiscard]] WireFormat wire_format() const noexcept;
  [[nodiscard]] RangeScale range_scale() const noexcept;
  [[nodiscard]] std::string device_id() const;
  [[nodiscard]] AravisStatistics aravis_statistics() const;
  [[nodiscard]] bool control_lost() const noexcept;
  // For tests and tools: runs after every successful open (also the reopens of the recovery ladder), e.g. to
  // install a fill pattern on a fake camera.
  void set_on_open(std::function<void(_ArvCamera*)> hook);
  [[nodiscard]] _ArvCamera* native() const noexcept;

 private:
  struct Impl;
  CameraConfig config_;
  std::unique_ptr<Impl> impl_;
};

Result<std::unique_ptr<Camera>> make_aravis_camera(const CameraConfig& config);

struct DeviceInfo {
  std::string id;           // what CameraConfig::device takes
  std::string physical_id;  // MAC address (GigE) or USB path
  std::string address;
  std::string vendor;
  std::string model;
  std::string serial;
  std::string protocol;  // "GigEVision", "USB3Vision", "Fake"
};

// Discovery. GigE Vision discovery broadcasts on every interface, so it runs only when `gige` is true;
// `fake` lists the in-process fake camera.
std::vector<DeviceInfo> list_devices(bool gige, bool usb3, bool fake);

}  // namespace rangesift::camera::aravis
