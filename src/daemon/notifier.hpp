#pragma once
// The systemd notification protocol behind a small interface: sd_notify when NOTIFY_SOCKET is set, otherwise
// a no-op, so the daemon runs the same on a laptop as under systemd.
#include <memory>
#include <string_view>

#include "base/clock.hpp"

namespace rangesift::daemon {

class Notifier {
 public:
  virtual ~Notifier() = default;
  virtual void ready() noexcept = 0;
  virtual void stopping() noexcept = 0;
  virtual void watchdog() noexcept = 0;
  virtual void status(std::string_view text) noexcept = 0;
  // The watchdog period systemd asked for (WATCHDOG_USEC), 0 if none.
  [[nodiscard]] virtual Nanos watchdog_timeout_ns() const noexcept = 0;
};

class NullNotifier final : public Notifier {
 public:
  void ready() noexcept override {}
  void stopping() noexcept override {}
  void watchdog() noexcept override {}
  void status(std::string_view) noexcept override {}
  [[nodiscard]] Nanos watchdog_timeout_ns() const noexcept override { return 0; }
};

// sd_notify(3) if NOTIFY_SOCKET is set, else NullNotifier.
std::unique_ptr<Notifier> make_notifier();

}  // namespace rangesift::daemon
