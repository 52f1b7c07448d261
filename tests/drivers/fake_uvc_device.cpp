#include "fake_uvc_device.hpp"

#include <libv4l-plugin.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <ctime>

namespace rangesift::camera::v4l2::testing {
namespace {

constexpr std::uint32_t kOffsetStride = 0x1000000;

int fail_errno(int e) {
  errno = e;
  return -1;
}

template <std::size_t N>
void copy_name(std::uint8_t (&dst)[N], const std::string& s) {
  std::memset(dst, 0, N);
  std::memcpy(dst, s.data(), std::min(N - 1, s.size()));
}

}  // namespace

std::uint32_t fake_bytes_per_pixel(std::uint32_t f) {
  switch (f) {
    case V4L2_PIX_FMT_YUYV:
    case V4L2_PIX_FMT_UYVY:
    case V4L2_PIX_FMT_Z16:
    case V4L2_PIX_FMT_Y16:
      return 2;
    case V4L2_PIX_FMT_RGB24:
    case V4L2_PIX_FMT_BGR24:
      return 3;
    case V4L2_PIX_FMT_GREY:
    case V4L2_PIX_FMT_SRGGB8:
      return 1;
    default:
      return 0;
  }
}

FakeUvcDevice::FakeUvcDevice(std::string path, FakeCameraModel model)
    : path_(std::move(path)), model_(std::move(model)) {
  controls_[V4L2_CID_EXPOSURE_AUTO] = {"Auto Exposure", 0, 3, 1, 3, 3, V4L2_CTRL_TYPE_MENU};
  controls_[V4L2_CID_EXPOSURE_ABSOLUTE] = {"Exposure Time, Absolute", 1, 10000, 1, 156, 156, V4L2_CTRL_TYPE_INTEGER};
  controls_[V4L2_CID_GAIN] = {"Gain", 0, 255, 1, 0, 0, V4L2_CTRL_TYPE_INTEGER};
  controls_[V4L2_CID_BRIGHTNESS] = {"Brightness", -64, 64, 1, 0, 0, V4L2_CTRL_TYPE_INTEGER};
  v4l2_format f{};
  f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  f.fmt.pix.pixelformat = model_.formats.front();
  f.fmt.pix.width = model_.sizes.front().first;
  f.fmt.pix.height = model_.sizes.front().second;
  negotiate(&f, true);
  tpf_ = {1, model_.fps.front()};
}

void FakeUvcDevice::unplug() {
  gone_ = true;
  streaming_ = false;
}

void FakeUvcDevice::replug() {
  // A new device instance: the old file descriptors stay dead (ENODEV) until closed.
  gone_ = false;
  buffers_.clear();
  queued_.clear();
  done_.clear();
  mapped_ = 0;
  dead_fds_.insert(dead_fds_.end(), open_fds_.begin(), open_fds_.end());
  open_fds_.clear();
}

int FakeUvcDevice::open(const char* path, int) {
  if (gone_ || path_ != path) return fail_errno(ENOENT);
  open_fds_.push_back(next_fd_);
  return next_fd_++;
}

int FakeUvcDevice::close(int fd) {
  if (auto dead = std::find(dead_fds_.begin(), dead_fds_.end(), fd); dead != dead_fds_.end()) {
    dead_fds_.erase(dead);
    return 0;
  }
  auto it = std::find(open_fds_.begin(), open_fds_.end(), fd);
  if (it == open_fds_.end()) return fail_errno(EBADF);
  open_fds_.erase(it);
  if (open_fds_.empty()) {  // last close: the kernel stops streaming and frees the queue
    streaming_ = false;
    queued_.clear();
    done_.clear();
    if (mapped_ == 0) buffers_.clear();
  }
  return 0;
}

int FakeUvcDevice::negotiate(v4l2_format* f, bool apply) {
  if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail_errno(EINVAL);
  auto& p = f->fmt.pix;
  // Like uvcvideo: an unsupported format becomes the first offered one; the size becomes the nearest offered one.
  if (std::find(model_.formats.begin(), model_.formats.end(), p.pixelformat) == model_.formats.end())
    p.pixelformat = model_.formats.front();
  auto best = model_.sizes.front();
  long best_d = LONG_MAX;
  for (auto s : model_.sizes) {
    const long d = std::labs(static_cast<long>(s.first) - static_cast<long>(p.width)) +
                   std::labs(static_cast<long>(s.second) - static_cast<long>(p.height));
    if (d < best_d) best_d = d, best = s;
  }
  p.width = best.first;
  p.height = best.second;
  p.field = V4L2_FIELD_NONE;
  const std::uint32_t bpp = fake_bytes_per_pixel(p.pixelformat);
  p.bytesperline = p.width * bpp;
  p.sizeimage = bpp ? p.bytesperline * p.height : p.width * p.height * 2;  // MJPEG: worst case
  p.colorspace = V4L2_COLORSPACE_SRGB;
  if (apply) fmt_ = p;
  return 0;
}

bool FakeUvcDevice::produce_one() {
  if (!streaming_ || queued_.empty() || budget_ == 0) return false;
  if (budget_ > 0) --budget_;
  const std::uint32_t i = queued_.front();
  queued_.pop_front();
  Buffer& b = buffers_[i];
  b.queued = false;
  std::size_t used = fmt_.sizeimage;
  if (filler_) {
    used = filler_(fmt_.pixelformat, fmt_.width, fmt_.height, fmt_.bytesperline, b.mem.data(), b.mem.size(), sequence_);
  } else {
    for (std::size_t k = 0; k < used; ++k) b.mem[k] = static_cast<std::uint8_t>(k + sequence_);
  }
  timespec ts{};
  clock_gettime(model_.monotonic_timestamps ? CLOCK_MONOTONIC : CLOCK_REALTIME, &ts);
  b.info.bytesused = static_cast<std::uint32_t>(used);
  b.info.timestamp.tv_sec = ts.tv_sec;
  b.info.timestamp.tv_usec = ts.tv_nsec / 1000;
  b.info.sequence = sequence_++;
  b.info.field = V4L2_FIELD_NONE;
  b.info.flags = (model_.monotonic_timestamps ? V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC : V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN) |
                 V4L2_BUF_FLAG_DONE;
  if (corrupt_next_) {
    b.info.flags |= V4L2_BUF_FLAG_ERROR;
    corrupt_next_ = false;
  }
  done_.push_back(i);
  return true;
}

int FakeUvcDevice::poll(pollfd* fds, nfds_t nfds, int) {
  int ready = 0;
  for (nfds_t k = 0; k < nfds; ++k) {
    fds[k].revents = 0;
    if (gone_) {
      fds[k].revents = POLLERR | POLLHUP;
    } else if (!streaming_) {
      fds[k].revents = POLLERR;  // like videobuf2: polling a queue that is not streaming
    } else if (!done_.empty() || produce_one()) {
      fds[k].revents = POLLIN | POLLRDNORM;
    }
    ready += fds[k].revents != 0;
  }
  return ready;  // 0 = timed out; returned at once so tests never wait
}

void* FakeUvcDevice::mmap(std::size_t length, int, int, int fd, off_t offset) {
  if (gone_ || std::find(open_fds_.begin(), open_fds_.end(), fd) == open_fds_.end()) {
    errno = gone_ ? ENODEV : EBADF;
    return MAP_FAILED;
  }
  const auto i = static_cast<std::size_t>(offset / kOffsetStride);
  if (offset % kOffsetStride != 0 || i >= buffers_.size() || length > buffers_[i].mem.size()) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  ++mapped_;
  return buffers_[i].mem.data();
}

int FakeUvcDevice::munmap(void*, std::size_t) {
  if (mapped_ > 0) --mapped_;
  return 0;
}

int FakeUvcDevice::ioctl(int fd, unsigned long request, void* arg) {
  if (std::find(dead_fds_.begin(), dead_fds_.end(), fd) != dead_fds_.end()) return fail_errno(ENODEV);
  if (std::find(open_fds_.begin(), open_fds_.end(), fd) == open_fds_.end()) return fail_errno(EBADF);
  if (gone_) return fail_errno(ENODEV);
  return do_ioctl(request, arg);
}

int FakeUvcDevice::do_ioctl(unsigned long request, void* arg) {
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* c = static_cast<v4l2_capability*>(arg);
      *c = {};
      copy_name(c->driver, model_.driver);
      copy_name(c->card, model_.card);
      copy_name(c->bus_info, "usb-fake-1.2");
      c->version = 0x060100;
      c->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
      c->capabilities = c->device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* f = static_cast<v4l2_fmtdesc*>(arg);
      if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || f->index >= model_.formats.size()) return fail_errno(EINVAL);
      f->pixelformat = model_.formats[f->index];
      f->flags = f->pixelformat == V4L2_PIX_FMT_MJPEG ? V4L2_FMT_FLAG_COMPRESSED : 0;
      copy_name(f->description, f->pixelformat == V4L2_PIX_FMT_MJPEG ? "Motion-JPEG" : "raw");
      return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: {
      auto* s = static_cast<v4l2_frmsizeenum*>(arg);
      if (s->index >= model_.sizes.size() ||
          std::find(model_.formats.begin(), model_.formats.end(), s->pixel_format) == model_.formats.end())
        return fail_errno(EINVAL);
      s->type = V4L2_FRMSIZE_TYPE_DISCRETE;
      s->discrete = {model_.sizes[s->index].first, model_.sizes[s->index].second};
      return 0;
    }
    case VIDIOC_G_FMT: {
      auto* f = static_cast<v4l2_format*>(arg);
      if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail_errno(EINVAL);
      f->fmt.pix = fmt_;
      return 0;
    }
    case VIDIOC_TRY_FMT:
      return negotiate(static_cast<v4l2_format*>(arg), false);
    case VIDIOC_S_FMT:
      if (!buffers_.empty()) return fail_errno(EBUSY);  // buffers allocated: the format is locked
      return negotiate(static_cast<v4l2_format*>(arg), true);
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto* p = static_cast<v4l2_streamparm*>(arg);
      if (p->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail_errno(EINVAL);
      if (request == VIDIOC_S_PARM && p->parm.capture.timeperframe.numerator > 0) {
        const double want =
            static_cast<double>(p->parm.capture.timeperframe.denominator) / p->parm.capture.timeperframe.numerator;
        std::uint32_t best = model_.fps.front();
        for (auto f : model_.fps)
          if (std::abs(f - want) < std::abs(best - want)) best = f;
        tpf_ = {1, best};
      }
      p->parm.capture = {};
      p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      p->parm.capture.timeperframe = tpf_;
      return 0;
    }
    case VIDIOC_QUERYCTRL: {
      auto* q = static_cast<v4l2_queryctrl*>(arg);
      std::map<std::uint32_t, Control>::iterator it;
      if (q->id & V4L2_CTRL_FLAG_NEXT_CTRL) {
        it = controls_.upper_bound(q->id & ~V4L2_CTRL_FLAG_NEXT_CTRL);
      } else {
        it = controls_.find(q->id);
      }
      if (it == controls_.end()) return fail_errno(EINVAL);
      *q = {};
      q->id = it->first;
      q->type = it->second.type;
      copy_name(q->name, it->second.name);
      q->minimum = it->second.min;
      q->maximum = it->second.max;
      q->step = it->second.step;
      q->default_value = it->second.def;
      return 0;
    }
    case VIDIOC_G_CTRL:
    case VIDIOC_S_CTRL: {
      auto* c = static_cast<v4l2_control*>(arg);
      auto it = controls_.find(c->id);
      if (it == controls_.end()) return fail_errno(EINVAL);
      if (request == VIDIOC_G_CTRL) {
        c->value = it->second.value;
        return 0;
      }
      if (c->value < it->second.min || c->value > it->second.max) return fail_errno(ERANGE);
      // UVC: the absolute exposure is read-only while auto exposure is on.
      if (c->id == V4L2_CID_EXPOSURE_ABSOLUTE && controls_[V4L2_CID_EXPOSURE_AUTO].value != V4L2_EXPOSURE_MANUAL)
        return fail_errno(EACCES);
      it->second.value = c->value;
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* r = static_cast<v4l2_requestbuffers*>(arg);
      if (r->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || r->memory != V4L2_MEMORY_MMAP) return fail_errno(EINVAL);
      if (streaming_) return fail_errno(EBUSY);
      if (r->count == 0) {
        if (mapped_ > 0) return fail_errno(EBUSY);
        buffers_.clear();
        queued_.clear();
        done_.clear();
        return 0;
      }
      if (mapped_ > 0) return fail_errno(EBUSY);
      r->count = std::clamp<std::uint32_t>(r->count, 2, 8);
      buffers_.assign(r->count, {});
      for (std::uint32_t i = 0; i < r->count; ++i) {
        buffers_[i].mem.assign(fmt_.sizeimage, 0);
        auto& b = buffers_[i].info;
        b.index = i;
        b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        b.memory = V4L2_MEMORY_MMAP;
        b.length = fmt_.sizeimage;
        b.m.offset = i * kOffsetStride;
      }
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= buffers_.size()) return fail_errno(EINVAL);
      *b = buffers_[b->index].info;
      return 0;
    }
    case VIDIOC_QBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= buffers_.size() || b->memory != V4L2_MEMORY_MMAP || buffers_[b->index].queued ||
          std::find(done_.begin(), done_.end(), b->index) != done_.end())
        return fail_errno(EINVAL);
      buffers_[b->index].queued = true;
      buffers_[b->index].info.flags = 0;
      queued_.push_back(b->index);
      return 0;
    }
    case VIDIOC_DQBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (!streaming_) return fail_errno(EINVAL);
      if (dqbuf_errno_ != 0) {
        const int e = dqbuf_errno_;
        dqbuf_errno_ = 0;
        return fail_errno(e);
      }
      if (done_.empty()) return fail_errno(EAGAIN);
      const std::uint32_t i = done_.front();
      done_.pop_front();
      *b = buffers_[i].info;
      return 0;
    }
    case VIDIOC_STREAMON:
      if (buffers_.empty()) return fail_errno(EINVAL);
      streaming_ = true;
      ++streamon_calls_;
      return 0;
    case VIDIOC_STREAMOFF:
      streaming_ = false;
      for (auto& b : buffers_) b.queued = false;
      queued_.clear();
      done_.clear();
      return 0;
    default:
      return fail_errno(ENOTTY);
  }
}

// libv4lconvert calls back into the device through this table (format enumeration and TRY_FMT).
namespace {
void* ops_init(int) { return nullptr; }
void ops_close(void*) {}
int ops_ioctl(void* priv, int fd, unsigned long request, void* arg) {
  return static_cast<FakeUvcDevice*>(priv)->ioctl(fd, request, arg);
}
ssize_t ops_read(void*, int, void*, size_t) {
  errno = EINVAL;
  return -1;
}
ssize_t ops_write(void*, int, const void*, size_t) {
  errno = EINVAL;
  return -1;
}
const libv4l_dev_ops kOps = {ops_init, ops_close, ops_ioctl, ops_read, ops_write, nullptr,
                             nullptr,  nullptr,   nullptr,   nullptr,  nullptr,   nullptr};
}  // namespace

const libv4l_dev_ops* FakeUvcDevice::v4lconvert_ops() { return &kOps; }

}  // namespace rangesift::camera::v4l2::testing
