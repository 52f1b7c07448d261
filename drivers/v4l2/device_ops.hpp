#pragma once
// The few system calls the V4L2 driver makes, behind one small interface so tests can put an in-process fake
// UVC device underneath (there is no /dev/video* on a build machine). Same contract as the system calls:
// -1 (or MAP_FAILED) and errno on failure.
#include <poll.h>
#include <sys/types.h>

#include <cstddef>

namespace rangesift::camera::v4l2 {

class DeviceOps {
 public:
  virtual ~DeviceOps() = default;
  DeviceOps() = default;
  DeviceOps(const DeviceOps&) = delete;
  DeviceOps& operator=(const DeviceOps&) = delete;

  virtual int open(const char* path, int flags) = 0;
  virtual int close(int fd) = 0;
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  virtual void* mmap(std::size_t length, int prot, int flags, int fd, off_t offset) = 0;
  virtual int munmap(void* addr, std::size_t length) = 0;
  virtual int poll(pollfd* fds, nfds_t nfds, int timeout_ms) = 0;
};

// The real thing: ::open, ::ioctl, ... on the kernel's device nodes.
DeviceOps& system_device_ops();

}  // namespace rangesift::camera::v4l2
