#include "v4l2/v4l2_camera.hpp"

#include <fcntl.h>
#include <libv4l-plugin.h>
#include <libv4lconvert.h>
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <optional>
#include <utility>

#include "base/log.hpp"
#include "camera/timeouts.hpp"
#include "camera/timestamp_mapper.hpp"

namespace rangesift::camera::v4l2 {
namespace {

double param_or(const CameraConfig& c, const char* key, double fallback) {
  auto it = c.params.find(key);
  return it == c.params.end() ? fallback : it->second;
}

// The formats we ask for, best first: no conversion, then cheap conversions, MJPEG never by default (it needs
// a JPEG decode per frame; see drivers/v4l2/README.md).
std::vector<std::uint32_t> preferred_formats(PixelFormat f) {
  switch (f) {
    case PixelFormat::bgr8:
    case PixelFormat::rgb8:
      return {V4L2_PIX_FMT_BGR24,  V4L2_PIX_FMT_RGB24,  V4L2_PIX_FMT_YUYV,   V4L2_PIX_FMT_UYVY, V4L2_PIX_FMT_SRGGB8,
              V4L2_PIX_FMT_SBGGR8, V4L2_PIX_FMT_SGBRG8, V4L2_PIX_FMT_SGRBG8, V4L2_PIX_FMT_GREY};
    case PixelFormat::grey8:
      return {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_UYVY, V4L2_PIX_FMT_BGR24, V4L2_PIX_FMT_RGB24};
    case PixelFormat::range_u16:
    case PixelFormat::range_f32:
      return {V4L2_PIX_FMT_Z16, V4L2_PIX_FMT_Y16};
  }
  return {};
}

Nanos timeval_ns(const timeval& tv) { return Nanos{tv.tv_sec} * 1'000'000'000 + Nanos{tv.tv_usec} * 1000; }

}  // namespace

struct V4l2Camera::Clock {
  TimestampMapper mapper;
};

// MJPEG frames decoded by libv4lconvert (libjpeg) into a scratch BGR buffer allocated once at configure().
// libv4lconvert talks to the device through our DeviceOps, so the fake device serves it in tests too.
struct V4l2Camera::MjpegDecoder {
  static int ioctl(void* priv, int fd, unsigned long request, void* arg) {
    return static_cast<DeviceOps*>(priv)->ioctl(fd, request, arg);
  }
  static void* init(int) { return nullptr; }
  static void close(void*) {}
  static constexpr libv4l_dev_ops kOps = {init,    close,   ioctl,   nullptr, nullptr, nullptr,
                                          nullptr, nullptr, nullptr, nullptr, nullptr, nullptr};
  v4lconvert_data* data = nullptr;
  std::vector<std::uint8_t> bgr;
  ~MjpegDecoder() {
    if (data) v4lconvert_destroy(data);
  }
};

Result<std::uint32_t> fourcc_from_string(std::string_view s) {
  if (s.empty() || s.size() > 4)
    return fail(Errc::invalid_argument, "pixel format \"" + std::string(s) + "\" is not a 1-4 character fourcc");
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const char c = i < s.size() ? s[i] : ' ';
    if (!std::isprint(static_cast<unsigned char>(c)))
      return fail(Errc::invalid_argument, "pixel format \"" + std::string(s) + "\" has a non-printable character");
    v |= static_cast<std::uint32_t>(static_cast<unsigned char>(c)) << (8 * i);
  }
  return v;
}

std::string fourcc_to_string(std::uint32_t f) {
  std::string s;
  for (int i = 0; i < 4; ++i) s += static_cast<char>((f >> (8 * i)) & 0xff);
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

std::optional<WireFormat> wire_format_of(std::uint32_t fourcc) noexcept {
  switch (fourcc) {
    case V4L2_PIX_FMT_YUYV:
      return WireFormat::yuyv;
    case V4L2_PIX_FMT_UYVY:
      return WireFormat::uyvy;
    case V4L2_PIX_FMT_RGB24:
      return WireFormat::rgb8;
    case V4L2_PIX_FMT_BGR24:
      return WireFormat::bgr8;
    case V4L2_PIX_FMT_GREY:
      return WireFormat::grey8;
    case V4L2_PIX_FMT_SRGGB8:
      return WireFormat::bayer_rg8;
    case V4L2_PIX_FMT_SBGGR8:
      return WireFormat::bayer_bg8;
    case V4L2_PIX_FMT_SGBRG8:
      return WireFormat::bayer_gb8;
    case V4L2_PIX_FMT_SGRBG8:
      return WireFormat::bayer_gr8;
    case V4L2_PIX_FMT_Z16:
    case V4L2_PIX_FMT_Y16:
      return WireFormat::u16;
    case V4L2_PIX_FMT_MJPEG:
    case V4L2_PIX_FMT_JPEG:
      return WireFormat::mjpeg;
    default:
      return std::nullopt;
  }
}

Result<DeviceDescription> describe_device(DeviceOps& ops, const std::string& path) {
  const int fd = ops.open(path.c_str(), O_RDWR | O_NONBLOCK);
  if (fd < 0) return fail(Errc::not_found, "open(" + path + ")", errno);
  DeviceDescription d;
  d.path = path;
  v4l2_capability cap{};
  if (ops.ioctl(fd, VIDIOC_QUERYCAP, &cap) != 0) {
    const int e = errno;
    ops.close(fd);
    return fail(Errc::io, path + ": VIDIOC_QUERYCAP (not a V4L2 device?)", e);
  }
  d.driver = reinterpret_cast<const char*>(cap.driver);
  d.card = reinterpret_cast<const char*>(cap.card);
  d.bus = reinterpret_cast<const char*>(cap.bus_info);
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  d.capture = (caps & V4L2_CAP_VIDEO_CAPTURE) != 0;
  d.streaming = (caps & V4L2_CAP_STREAMING) != 0;
  for (std::uint32_t i = 0;; ++i) {
    v4l2_fmtdesc f{};
    f.index = i;
    f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (ops.ioctl(fd, VIDIOC_ENUM_FMT, &f) != 0) break;  // EINVAL ends the list
    d.formats.push_back(f.pixelformat);
  }
  ops.close(fd);
  return d;
}

V4l2Camera::V4l2Camera(CameraConfig config, DeviceOps& ops)
    : config_(std::move(config)), ops_(ops), clock_(std::make_unique<Clock>()) {}

V4l2Camera::~V4l2Camera() {
  (void)stop();
  mjpeg_.reset();
  close_fd();
}

Status V4l2Camera::xioctl(unsigned long request, void* arg, const char* what) {
  for (;;) {
    if (ops_.ioctl(fd_, request, arg) == 0) return {};
    if (errno == EINTR) continue;
    return fail(errno == ENODEV ? Errc::not_found : Errc::io,
                "camera '" + config_.name + "' (" + config_.device + "): " + what, errno);
  }
}

void V4l2Camera::close_fd() {
  if (fd_ >= 0) ops_.close(fd_);
  fd_ = -1;
}

Status V4l2Camera::open() {
  if (fd_ >= 0) return {};
  if (config_.device.empty()) return fail(Errc::invalid_argument, "camera '" + config_.name + "': device is empty");
  // Non-blocking: DQBUF never blocks; poll() with the frame timeout does the waiting.
  fd_ = ops_.open(config_.device.c_str(), O_RDWR | O_NONBLOCK);
  if (fd_ < 0)
    return fail(errno == ENOENT || errno == ENODEV ? Errc::not_found : Errc::io,
                "camera '" + config_.name + "': open(" + config_.device + ")", errno);
  v4l2_capability cap{};
  if (auto st = xioctl(VIDIOC_QUERYCAP, &cap, "VIDIOC_QUERYCAP"); !st) {
    close_fd();
    return st;
  }
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
    close_fd();
    return fail(Errc::unsupported, "camera '" + config_.name + "': " + config_.device +
                                       " is not a streaming video capture device (capabilities 0x" +
                                       std::to_string(caps) + ")");
  }
  clock_->mapper.reset();
  have_sequence_ = false;
  RS_LOG(info, "camera", "%s: opened %s: %s (%s, %s)", config_.name.c_str(), config_.device.c_str(),
         reinterpret_cast<const char*>(cap.card), reinterpret_cast<const char*>(cap.driver),
         reinterpret_cast<const char*>(cap.bus_info));
  return {};
}

Status V4l2Camera::choose_format(const Settings& settings) {
  std::vector<std::uint32_t> offered;
  for (std::uint32_t i = 0;; ++i) {
    v4l2_fmtdesc f{};
    f.index = i;
    f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (ops_.ioctl(fd_, VIDIOC_ENUM_FMT, &f) != 0) break;
    offered.push_back(f.pixelformat);
  }
  const std::string where = "camera '" + config_.name + "' (" + config_.device + "): ";
  const auto mj = config_.options.find("mjpeg");
  if (mj != config_.options.end() && mj->second != "decode" && mj->second != "off")
    return fail(Errc::invalid_argument,
                where + "options.mjpeg = \"" + mj->second + "\": expected \"decode\" or \"off\"");
  const bool mjpeg_allowed = mj != config_.options.end() && mj->second == "decode";
  std::uint32_t want = 0;
  if (auto it = config_.options.find("pixel_format"); it != config_.options.end()) {
    auto f = fourcc_from_string(it->second);
    if (!f) return std::unexpected(f.error().context(where + "options.pixel_format"));
    if (std::find(offered.begin(), offered.end(), *f) == offered.end())
      return fail(Errc::unsupported, where + "pixel_format \"" + it->second + "\" is not offered by the camera");
    want = *f;
  } else {
    auto preferred = preferred_formats(settings.format);
    if (mjpeg_allowed && (settings.format == PixelFormat::bgr8 || settings.format == PixelFormat::rgb8 ||
                          settings.format == PixelFormat::grey8))
      preferred.push_back(V4L2_PIX_FMT_MJPEG);
    for (auto f : preferred)
      if (std::find(offered.begin(), offered.end(), f) != offered.end()) {
        want = f;
        break;
      }
  }
  if (want == 0) {
    std::string list;
    for (auto f : offered) list += (list.empty() ? "" : ", ") + fourcc_to_string(f);
    return fail(Errc::unsupported, where + "no offered format converts to " + std::string(to_string(settings.format)) +
                                       " (offers: " + list + ")");
  }
  const auto wire = wire_format_of(want);
  const bool decode_mjpeg =
      wire == WireFormat::mjpeg && mjpeg_allowed && convertible(WireFormat::bgr8, settings.format);
  if (!wire || (!convertible(*wire, settings.format) && !decode_mjpeg))
    return fail(Errc::unsupported,
                where + fourcc_to_string(want) + " cannot be converted to " + std::string(to_string(settings.format)) +
                    (want == V4L2_PIX_FMT_MJPEG ? " (MJPEG costs ~14 ms per 1296x964 frame to decode: enable it with "
                                                  "options.mjpeg = \"decode\", see bench/results/drivers.md)"
                                                : ""));

  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (auto st = xioctl(VIDIOC_G_FMT, &fmt, "VIDIOC_G_FMT"); !st) return st;
  fmt.fmt.pix.pixelformat = want;
  if (settings.width > 0) fmt.fmt.pix.width = static_cast<std::uint32_t>(settings.width);
  if (settings.height > 0) fmt.fmt.pix.height = static_cast<std::uint32_t>(settings.height);
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  fmt.fmt.pix.bytesperline = 0;  // let the driver choose its padding
  if (auto st = xioctl(VIDIOC_S_FMT, &fmt, "VIDIOC_S_FMT"); !st) return st;
  // S_FMT may adjust anything: take what the driver says it will deliver.
  if (fmt.fmt.pix.pixelformat != want)
    return fail(Errc::unsupported, where + "asked for " + fourcc_to_string(want) + ", driver chose " +
                                       fourcc_to_string(fmt.fmt.pix.pixelformat));
  fourcc_ = want;
  wire_ = *wire;
  width_ = static_cast<std::int32_t>(fmt.fmt.pix.width);
  height_ = static_cast<std::int32_t>(fmt.fmt.pix.height);
  stride_ = static_cast<std::int32_t>(fmt.fmt.pix.bytesperline);
  mjpeg_.reset();
  if (decode_mjpeg) {
    mjpeg_ = std::make_unique<MjpegDecoder>();
    mjpeg_->data = v4lconvert_create_with_dev_ops(fd_, &ops_, &MjpegDecoder::kOps);
    if (!mjpeg_->data) return fail(Errc::internal, where + "libv4lconvert could not be set up for MJPEG");
    mjpeg_->bgr.assign(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 3, 0);
  }
  if ((settings.width > 0 && settings.width != width_) || (settings.height > 0 && settings.height != height_))
    RS_LOG(warning, "camera", "%s: asked for %dx%d, the camera delivers %dx%d", config_.name.c_str(), settings.width,
           settings.height, width_, height_);
  return {};
}

Status V4l2Camera::set_frame_rate(double fps) {
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (ops_.ioctl(fd_, VIDIOC_G_PARM, &parm) != 0) return {};  // no frame-rate control: keep the camera's
  if (fps > 0 && (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
    // The time per frame as a fraction: 1000 / (fps * 1000) keeps fractional rates such as 29.97.
    parm.parm.capture.timeperframe.numerator = 1000;
    parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::lround(fps * 1000));
    if (auto st = xioctl(VIDIOC_S_PARM, &parm, "VIDIOC_S_PARM (frame rate)"); !st) return st;
  }
  const auto& tpf = parm.parm.capture.timeperframe;
  fps_ = (tpf.numerator > 0 && tpf.denominator > 0) ? static_cast<double>(tpf.denominator) / tpf.numerator : 0.0;
  return {};
}

Status V4l2Camera::set_control(std::uint32_t id, std::int32_t value, const char* what) {
  v4l2_control c{};
  c.id = id;
  c.value = value;
  return xioctl(VIDIOC_S_CTRL, &c, what);
}

Status V4l2Camera::configure(const Settings& settings) {
  if (fd_ < 0) return fail(Errc::invalid_argument, "camera '" + config_.name + "': configure() before open()");
  if (streaming_) return fail(Errc::busy, "camera '" + config_.name + "': configure() while streaming");
  if (auto st = choose_format(settings); !st) return st;
  if (auto st = set_frame_rate(settings.fps); !st) return st;
  if (settings.exposure_us > 0) {
    // UVC: manual exposure first, then the absolute exposure in units of 100 us.
    (void)set_control(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL, "V4L2_CID_EXPOSURE_AUTO");
    if (auto st = set_control(V4L2_CID_EXPOSURE_ABSOLUTE,
                              static_cast<std::int32_t>(std::lround(settings.exposure_us / 100.0)),
                              "V4L2_CID_EXPOSURE_ABSOLUTE");
        !st)
      return st;
  }
  if (settings.gain_db >= 0) {
    // UVC gain has no unit: the configured value is passed as the control's raw value.
    if (auto st = set_control(V4L2_CID_GAIN, static_cast<std::int32_t>(std::lround(settings.gain_db)), "V4L2_CID_GAIN");
        !st)
      return st;
  }
  TimeoutPolicy policy;
  policy.periods = param_or(config_, "timeout_periods", policy.periods);
  policy.floor_ns = ms_to_ns(param_or(config_, "timeout_floor_ms", 0));
  auto timeout = derive_frame_timeout(config_.name, settings, fps_, policy);
  if (!timeout) return std::unexpected(timeout.error());
  timeout_ns_ = *timeout;
  settings_ = settings;
  configured_ = true;
  RS_LOG(info, "camera", "%s: %s %dx%d (stride %d) -> %s, %.2f fps, timeout %.1f ms", config_.name.c_str(),
         fourcc_to_string(fourcc_).c_str(), width_, height_, stride_, std::string(to_string(settings.format)).c_str(),
         fps_, ns_to_ms(timeout_ns_));
  return {};
}

Status V4l2Camera::queue(std::uint32_t index) {
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = index;
  if (auto st = xioctl(VIDIOC_QBUF, &b, "VIDIOC_QBUF"); !st) return st;
  buffers_[index].queued = true;
  return {};
}

Status V4l2Camera::start() {
  if (fd_ < 0 || !configured_)
    return fail(Errc::invalid_argument, "camera '" + config_.name + "': start() before open() and configure()");
  if (streaming_) return {};
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(std::max(2.0, param_or(config_, "buffers", 4)));
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (auto st = xioctl(VIDIOC_REQBUFS, &req, "VIDIOC_REQBUFS"); !st) return st;
  if (req.count < 2)
    return fail(Errc::exhausted,
                "camera '" + config_.name + "': driver granted " + std::to_string(req.count) + " buffers");
  buffers_.assign(req.count, {});
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (auto st = xioctl(VIDIOC_QUERYBUF, &b, "VIDIOC_QUERYBUF"); !st) {
      (void)unmap_all();
      return st;
    }
    void* p = ops_.mmap(b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, static_cast<off_t>(b.m.offset));
    if (p == MAP_FAILED) {
      const int e = errno;
      (void)unmap_all();
      return fail(Errc::io, "camera '" + config_.name + "': mmap buffer " + std::to_string(i), e);
    }
    buffers_[i] = {p, b.length, false};
  }
  for (std::uint32_t i = 0; i < req.count; ++i)
    if (auto st = queue(i); !st) {
      (void)unmap_all();
      return st;
    }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (auto st = xioctl(VIDIOC_STREAMON, &type, "VIDIOC_STREAMON"); !st) {
    (void)unmap_all();
    return st;
  }
  streaming_ = true;
  return {};
}

Result<PooledBuffer> V4l2Camera::dequeue(FramePool& pool, Nanos timeout_ns) {
  if (!streaming_) return fail(Errc::invalid_argument, "camera '" + config_.name + "': not streaming");
  if (timeout_ns <= 0) timeout_ns = timeout_ns_;
  pollfd p{fd_, POLLIN, 0};
  const int ms = static_cast<int>(std::max<Nanos>((timeout_ns + 999'999) / 1'000'000, 1));
  int r;
  do r = ops_.poll(&p, 1, ms);
  while (r < 0 && errno == EINTR);
  if (r < 0) {
    ++stats_.failures;
    return fail(Errc::io, "camera '" + config_.name + "': poll", errno);
  }
  if (r == 0) {
    ++stats_.timeouts;
    return fail(Errc::timeout,
                "camera '" + config_.name + "': no frame within " + std::to_string(ns_to_ms(timeout_ns)) + " ms");
  }
  if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) {
    ++stats_.failures;
    return fail(Errc::io,
                "camera '" + config_.name + "': device error (poll revents 0x" + std::to_string(p.revents) + ")");
  }
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  if (ops_.ioctl(fd_, VIDIOC_DQBUF, &b) != 0) {
    const int e = errno;
    if (e == EAGAIN) {
      ++stats_.timeouts;
      return fail(Errc::timeout, "camera '" + config_.name + "': poll woke without a frame");
    }
    ++stats_.failures;
    return fail(e == ENODEV ? Errc::not_found : Errc::io, "camera '" + config_.name + "': VIDIOC_DQBUF", e);
  }
  const Nanos t_dequeue = monotonic_ns();
  if (b.index >= buffers_.size()) {
    ++stats_.failures;
    return fail(Errc::internal, "camera '" + config_.name + "': driver returned buffer " + std::to_string(b.index));
  }
  buffers_[b.index].queued = false;
  // Every path below gives the buffer back to the driver.
  struct Requeue {
    V4l2Camera* self;
    std::uint32_t index;
    ~Requeue() { (void)self->queue(index); }
  } requeue{this, b.index};

  if (b.flags & V4L2_BUF_FLAG_ERROR) {
    ++stats_.failures;
    return fail(Errc::bad_input,
                "camera '" + config_.name + "': frame " + std::to_string(b.sequence) + " flagged corrupt");
  }
  auto out = PooledBuffer::acquire(pool);
  if (!out) {
    ++stats_.underruns;
    return fail(Errc::exhausted, "camera '" + config_.name + "': pool '" + pool.name() + "' empty");
  }
  WireFrame frame{wire_, static_cast<const std::byte*>(buffers_[b.index].data), b.bytesused, width_, height_, stride_};
  if (mjpeg_) {
    v4l2_format from{}, to{};
    from.type = to.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    from.fmt.pix.width = to.fmt.pix.width = static_cast<std::uint32_t>(width_);
    from.fmt.pix.height = to.fmt.pix.height = static_cast<std::uint32_t>(height_);
    from.fmt.pix.pixelformat = fourcc_;
    from.fmt.pix.sizeimage = b.bytesused;
    to.fmt.pix.pixelformat = V4L2_PIX_FMT_BGR24;
    to.fmt.pix.bytesperline = static_cast<std::uint32_t>(width_ * 3);
    to.fmt.pix.sizeimage = static_cast<std::uint32_t>(mjpeg_->bgr.size());
    const int n =
        v4lconvert_convert(mjpeg_->data, &from, &to, static_cast<std::uint8_t*>(buffers_[b.index].data),
                           static_cast<int>(b.bytesused), mjpeg_->bgr.data(), static_cast<int>(mjpeg_->bgr.size()));
    if (n != static_cast<int>(mjpeg_->bgr.size())) {
      ++stats_.failures;
      return fail(Errc::bad_input, "camera '" + config_.name + "': MJPEG frame " + std::to_string(b.sequence) +
                                       " does not decode: " + v4lconvert_get_error_message(mjpeg_->data));
    }
    frame = {
        WireFormat::bgr8, reinterpret_cast<const std::byte*>(mjpeg_->bgr.data()), mjpeg_->bgr.size(), width_, height_,
        width_ * 3};
  }
  RangeScale scale{config_.range_unit_mm, 0.0, config_.range_invalid_high};
  if (auto st = convert_frame(frame, settings_.format, scale, *out); !st) {
    ++stats_.failures;
    return std::unexpected(st.error().context("camera '" + config_.name + "'"));
  }
  // The sequence counter is 32 bits; frame ids are 64 (a 30 fps camera wraps it after 4.5 years, but a driver may
  // restart it on STREAMON: only the difference counts).
  frame_id_ = have_sequence_ ? frame_id_ + static_cast<std::uint32_t>(b.sequence - last_sequence_) : b.sequence;
  last_sequence_ = b.sequence;
  have_sequence_ = true;
  monotonic_ts_ = (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
  const Nanos ts = timeval_ns(b.timestamp);
  FrameMeta& m = out->meta();
  m.camera_id = static_cast<std::uint32_t>(param_or(config_, "camera_id", config_.role == Role::range ? 1 : 0));
  m.frame_id = frame_id_;
  // MONOTONIC timestamps are already on our clock; anything else (unknown or COPY) goes through the mapper.
  m.t_capture_ns = monotonic_ts_ ? ts : (ts > 0 ? clock_->mapper.map(ts, t_dequeue) : t_dequeue);
  m.t_dequeue_ns = t_dequeue;
  m.status = FrameStatus::ok;
  ++stats_.completed;
  return std::move(*out);
}

Status V4l2Camera::unmap_all() {
  for (auto& b : buffers_)
    if (b.data) ops_.munmap(b.data, b.length);
  buffers_.clear();
  if (fd_ >= 0) {
    v4l2_requestbuffers req{};
    req.count = 0;  // frees the driver's buffers
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    (void)ops_.ioctl(fd_, VIDIOC_REQBUFS, &req);
  }
  return {};
}

Status V4l2Camera::stop() {
  if (!streaming_) return {};
  streaming_ = false;
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  auto st = xioctl(VIDIOC_STREAMOFF, &type, "VIDIOC_STREAMOFF");  // also dequeues every buffer
  (void)unmap_all();
  if (!st && st.error().code() == Errc::not_found) return {};  // device gone: nothing left to stop
  return st;
}

Status V4l2Camera::recover(RecoveryStep step) {
  ++stats_.recoveries;
  switch (step) {
    case RecoveryStep::requeue:
      // A buffer the driver still owes us stays with it; one we failed to give back is queued again.
      for (std::uint32_t i = 0; i < buffers_.size(); ++i)
        if (!buffers_[i].queued)
          if (auto st = queue(i); !st) return st;
      return {};
    case RecoveryStep::restart_stream:
      if (auto st = stop(); !st) return st;
      return start();
    case RecoveryStep::reopen:
      (void)stop();
      mjpeg_.reset();  // holds the old file descriptor
      close_fd();
      if (auto st = open(); !st) return st;
      if (auto st = configure(settings_); !st) return st;
      return start();
    case RecoveryStep::usb_reset:
      break;
  }
  --stats_.recoveries;
  return fail(Errc::unsupported, "camera '" + config_.name + "': USB reset is done by the USB manager (usb_id)");
}

Status V4l2Camera::set_parameter(std::string_view name, double value) {
  if (fd_ < 0) return fail(Errc::invalid_argument, "camera '" + config_.name + "': not open");
  const std::string where = "camera '" + config_.name + "': " + std::string(name) + " = " + std::to_string(value);
  Status st;
  if (name == "exposure_us" || name == "integration_time_us") {
    (void)set_control(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL, "V4L2_CID_EXPOSURE_AUTO");
    st = set_control(V4L2_CID_EXPOSURE_ABSOLUTE, static_cast<std::int32_t>(std::lround(value / 100.0)),
                     "V4L2_CID_EXPOSURE_ABSOLUTE");
    if (st) settings_.exposure_us = value;
  } else if (name == "gain_db") {
    st = set_control(V4L2_CID_GAIN, static_cast<std::int32_t>(std::lround(value)), "V4L2_CID_GAIN");
    if (st) settings_.gain_db = value;
  } else {
    // Any control by its V4L2 name, lower case with '_' for ' ' ("white_balance_temperature").
    v4l2_queryctrl q{};
    q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
    bool found = false;
    while (ops_.ioctl(fd_, VIDIOC_QUERYCTRL, &q) == 0) {
      std::string n(reinterpret_cast<const char*>(q.name));
      for (auto& c : n) c = c == ' ' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (n == name && !(q.flags & V4L2_CTRL_FLAG_DISABLED)) {
        found = true;
        if (value < q.minimum || value > q.maximum)
          return fail(Errc::invalid_argument,
                      where + ": outside [" + std::to_string(q.minimum) + ", " + std::to_string(q.maximum) + "]");
        st = set_control(q.id, static_cast<std::int32_t>(std::lround(value)), "VIDIOC_S_CTRL");
        break;
      }
      q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
    }
    if (!found) return fail(Errc::not_found, where + ": no such parameter or V4L2 control");
  }
  if (!st) return std::unexpected(st.error().context(where));
  RS_LOG(notice, "camera", "%s", where.c_str());
  return {};
}

Result<double> V4l2Camera::get_parameter(std::string_view name) {
  const std::string where = "camera '" + config_.name + "': " + std::string(name);
  if (fd_ < 0) return fail(Errc::invalid_argument, where + ": camera not open");
  v4l2_control c{};
  double scale = 1;
  if (name == "exposure_us" || name == "integration_time_us") {
    c.id = V4L2_CID_EXPOSURE_ABSOLUTE;
    scale = 100;  // 100 us units
  } else if (name == "gain_db") {
    c.id = V4L2_CID_GAIN;
  } else {
    v4l2_queryctrl q{};
    q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
    while (c.id == 0 && ops_.ioctl(fd_, VIDIOC_QUERYCTRL, &q) == 0) {
      std::string n(reinterpret_cast<const char*>(q.name));
      for (auto& ch : n) ch = ch == ' ' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      if (n == name && !(q.flags & V4L2_CTRL_FLAG_DISABLED)) c.id = q.id;
      q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
    }
    if (c.id == 0) return fail(Errc::not_found, where + ": no such parameter or V4L2 control");
  }
  if (auto st = xioctl(VIDIOC_G_CTRL, &c, "VIDIOC_G_CTRL"); !st) return std::unexpected(st.error().context(where));
  return c.value * scale;
}

Result<std::unique_ptr<Camera>> make_v4l2_camera(const CameraConfig& config) {
  if (config.driver != Driver::v4l2)
    return fail(Errc::invalid_argument, "camera '" + config.name + "': not a v4l2 camera");
  if (config.device.empty())
    return fail(Errc::invalid_argument,
                "camera '" + config.name + "': driver = \"v4l2\" needs device = \"/dev/videoN\"");
  return std::make_unique<V4l2Camera>(config);
}

}  // namespace rangesift::camera::v4l2
