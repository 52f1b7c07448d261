#include "daemon/notifier.hpp"

#include <systemd/sd-daemon.h>

#include <cstdio>
#include <cstdlib>
#include <mutex>

#include "base/log.hpp"

namespace rangesift::daemon {
namespace {

class SystemdNotifier final : public Notifier {
 public:
  SystemdNotifier() {
    std::uint64_t usec = 0;
    if (sd_watchdog_enabled(0, &usec) > 0) timeout_ns_ = static_cast<Nanos>(usec) * 1000;
  }
  void ready() noexcept override { send("READY=1"); }
  void stopping() noexcept override { send("STOPPING=1"); }
  void watchdog() noexcept override { send("WATCHDOG=1"); }
  void status(std::string_view text) noexcept override {
    char line[512];
    std::snprintf(line, sizeof line, "STATUS=%.*s", static_cast<int>(text.size()), text.data());
    send(line);
  }
  [[nodiscard]] Nanos watchdog_timeout_ns() const noexcept override { return timeout_ns_; }

 private:
  // Called from the main and the watchdog thread; the lock guards the rate limiter, not sd_notify.
  void send(const char* msg) noexcept {
    const int rc = sd_notify(0, msg);
    std::lock_guard lock(mu_);
    if (rc < 0 && limit_.allow()) RS_LOG(warning, "daemon", "sd_notify(%s) failed: error %d", msg, -rc);
  }
  Nanos timeout_ns_ = 0;
  std::mutex mu_;
  log::RateLimit limit_{10'000'000'000, 1};
};

}  // namespace

std::unique_ptr<Notifier> make_notifier() {
  const char* sock = std::getenv("NOTIFY_SOCKET");
  if (sock == nullptr || *sock == '\0') return std::make_unique<NullNotifier>();
  return std::make_unique<SystemdNotifier>();
}

}  // namespace rangesift::daemon
