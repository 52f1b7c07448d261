#pragma once
// UVC colour and depth cameras through V4L2 mmap streaming: capability check, format negotiation (YUYV, UYVY,
// RGB24/BGR24, GREY, Bayer, MJPEG; Z16/Y16 for range), frame rate, exposure/gain controls, poll() with a
// timeout per dequeue, and STREAMOFF/ON and reopen as recovery steps. The kernel's buffers are requeued as soon
// as a frame is converted into a pool buffer. Every system call goes through DeviceOps (tests use a fake device).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "camera/camera.hpp"
#include "camera/camera_config.hpp"
#include "camera/convert.hpp"
#include "v4l2/device_ops.hpp"

namespace rangesift::camera::v4l2 {

// "YUYV" <-> V4L2_PIX_FMT_YUYV; Errc::invalid_argument for a string that is not 1-4 printable characters.
Result<std::uint32_t> fourcc_from_string(std::string_view s);
std::string fourcc_to_string(std::uint32_t fourcc);
// The wire format a V4L2 pixel format carries, or nullopt if we cannot convert it.
std::optional<WireFormat> wire_format_of(std::uint32_t fourcc) noexcept;

struct DeviceDescription {
  std::string path;
  std::string driver;  // "uvcvideo"
  std::string card;    // the camera's name
  std::string bus;     // "usb-0000:00:14.0-2"
  std::vector<std::uint32_t> formats;
  bool capture = false;
  bool streaming = false;
};

// VIDIOC_QUERYCAP + VIDIOC_ENUM_FMT on one device node.
Result<DeviceDescription> describe_device(DeviceOps& ops, const std::string& path);

class V4l2Camera final : public Camera {
 public:
  explicit V4l2Camera(CameraConfig config, DeviceOps& ops = system_device_ops());
  ~V4l2Camera() override;

  [[nodiscard]] std::string_view name() const noexcept override { return config_.name; }
  Status open() override;
  Status configure(const Settings& settings) override;
  Status start() override;
  Result<PooledBuffer> dequeue(FramePool& pool, Nanos timeout_ns) override;
  Status recover(RecoveryStep step) override;
  Status stop() override;
  [[nodiscard]] Stats stats() const override { return stats_; }
  Status set_parameter(std::string_view name, double value) override;
  Result<double> get_parameter(std::string_view name) override;

  [[nodiscard]] std::uint32_t pixel_format() const noexcept { return fourcc_; }
  [[nodiscard]] std::int32_t width() const noexcept { return width_; }
  [[nodiscard]] std::int32_t height() const noexcept { return height_; }
  [[nodiscard]] Nanos frame_timeout_ns() const noexcept { return timeout_ns_; }
  [[nodiscard]] bool monotonic_timestamps() const noexcept { return monotonic_ts_; }
  [[nodiscard]] std::size_t buffer_count() const noexcept { return buffers_.size(); }

 private:
  struct Mapped {
    void* data = nullptr;
    std::size_t length = 0;
    bool queued = false;
  };
  Status xioctl(unsigned long request, void* arg, const char* what);
  Status choose_format(const Settings& settings);
  Status set_frame_rate(double fps);
  Status set_control(std::uint32_t id, std::int32_t value, const char* what);
  Status queue(std::uint32_t index);
  Status unmap_all();
  void close_fd();

  CameraConfig config_;
  DeviceOps& ops_;
  int fd_ = -1;
  Settings settings_;
  bool configured_ = false;
  bool streaming_ = false;
  std::uint32_t fourcc_ = 0;
  WireFormat wire_ = WireFormat::grey8;
  std::int32_t width_ = 0, height_ = 0, stride_ = 0;
  double fps_ = 0;
  Nanos timeout_ns_ = 0;
  std::vector<Mapped> buffers_;
  bool monotonic_ts_ = false;
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  std::uint64_t frame_id_ = 0;
  Stats stats_;
  struct Clock;
  std::unique_ptr<Clock> clock_;
  struct MjpegDecoder;  // libv4lconvert, only with options.mjpeg = "decode"
  std::unique_ptr<MjpegDecoder> mjpeg_;
};

Result<std::unique_ptr<Camera>> make_v4l2_camera(const CameraConfig& config);

}  // namespace rangesift::camera::v4l2
