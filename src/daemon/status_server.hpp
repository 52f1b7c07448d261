#pragma once
// The unix stream socket `rangesift status` talks to: one request line in, one reply out, then close.
// The socket file is mode 0660 (owner and group only: the group of the daemon's user may read the status).
#include <atomic>
#include <functional>
#include <string>
#include <string_view>
#include <thread>

#include "base/error.hpp"

namespace rangesift::daemon {

class StatusServer {
 public:
  using Handler = std::function<std::string(std::string_view request)>;
  static Result<std::unique_ptr<StatusServer>> open(const std::string& path, Handler handler);
  ~StatusServer();
  void start();
  void stop() noexcept;

 private:
  StatusServer(std::string path, int fd, Handler handler);
  void run();
  std::string path_;
  int fd_;
  Handler handler_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Client side (rangesift status, tests): sends `request`, returns the whole reply.
Result<std::string> status_request(const std::string& path, std::string_view request, int timeout_ms = 2000);

}  // namespace rangesift::daemon
