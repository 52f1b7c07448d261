#pragma once
// An in-process fake UVC camera behind DeviceOps: the V4L2 ioctl semantics the driver relies on (capability
// query, format enumeration and S_FMT negotiation to the nearest offered size, frame-rate parameters, controls with
// ranges, REQBUFS/QUERYBUF/mmap, QBUF/DQBUF queues, STREAMON/OFF, EAGAIN on an empty queue) and injected faults
// (a corrupt frame, EIO from DQBUF, unplug = ENODEV/POLLERR, replug). Frames are produced on demand when the
// driver polls, so tests never sleep; a frame budget lets a test make the camera go silent.
#include <linux/videodev2.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "v4l2/device_ops.hpp"

struct libv4l_dev_ops;

namespace rangesift::camera::v4l2::testing {

struct FakeCameraModel {
  std::string card = "Fake UVC Camera";
  std::string driver = "uvcvideo";
  std::vector<std::uint32_t> formats = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG};
  std::vector<std::pair<std::uint32_t, std::uint32_t>> sizes = {{640, 480}, {320, 240}, {1296, 964}};
  std::vector<std::uint32_t> fps = {30, 18, 15};
  bool monotonic_timestamps = true;
};

class FakeUvcDevice final : public DeviceOps {
 public:
  // Writes one frame of the current format into `dst` (capacity `cap`); returns bytes used.
  using Filler = std::function<std::size_t(std::uint32_t fourcc, std::uint32_t w, std::uint32_t h, std::uint32_t stride,
                                           std::uint8_t* dst, std::size_t cap, std::uint32_t sequence)>;

  explicit FakeUvcDevice(std::string path, FakeCameraModel model = {});

  int open(const char* path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  void* mmap(std::size_t length, int prot, int flags, int fd, off_t offset) override;
  int munmap(void* addr, std::size_t length) override;
  int poll(pollfd* fds, nfds_t nfds, int timeout_ms) override;

  // Test controls.
  void set_filler(Filler f) { filler_ = std::move(f); }
  void set_frame_budget(long frames) { budget_ = frames; }  // < 0: unlimited
  void corrupt_next_frame() { corrupt_next_ = true; }
  void fail_next_dqbuf(int err) { dqbuf_errno_ = err; }
  void unplug();
  void replug();

  // Observations.
  [[nodiscard]] bool streaming() const { return streaming_; }
  [[nodiscard]] int open_count() const { return static_cast<int>(open_fds_.size()); }
  [[nodiscard]] int mapped() const { return mapped_; }
  [[nodiscard]] int streamon_calls() const { return streamon_calls_; }
  [[nodiscard]] std::int32_t control(std::uint32_t id) const { return controls_.at(id).value; }
  [[nodiscard]] const v4l2_pix_format& format() const { return fmt_; }
  [[nodiscard]] const v4l2_fract& timeperframe() const { return tpf_; }

  // libv4lconvert's device backend (v4lconvert_create_with_dev_ops) on this fake: the priv pointer is `this`.
  static const libv4l_dev_ops* v4lconvert_ops();

 private:
  struct Buffer {
    std::vector<std::uint8_t> mem;
    v4l2_buffer info{};
    bool queued = false;
  };
  struct Control {
    std::string name;
    std::int32_t min, max, step, def, value;
    std::uint32_t type;
  };
  int negotiate(v4l2_format* f, bool apply);
  bool produce_one();
  int do_ioctl(unsigned long request, void* arg);

  std::string path_;
  FakeCameraModel model_;
  std::vector<int> open_fds_;
  std::vector<int> dead_fds_;  // opened before an unplug: ENODEV until closed
  int next_fd_ = 1000;
  bool gone_ = false;
  v4l2_pix_format fmt_{};
  v4l2_fract tpf_{1, 30};
  std::map<std::uint32_t, Control> controls_;
  std::vector<Buffer> buffers_;
  std::deque<std::uint32_t> queued_, done_;
  bool streaming_ = false;
  int mapped_ = 0;
  int streamon_calls_ = 0;
  std::uint32_t sequence_ = 0;
  long budget_ = -1;
  bool corrupt_next_ = false;
  int dqbuf_errno_ = 0;
  Filler filler_;
};

// Bytes per pixel of an uncompressed V4L2 format (0 for MJPEG).
std::uint32_t fake_bytes_per_pixel(std::uint32_t fourcc);

}  // namespace rangesift::camera::v4l2::testing
