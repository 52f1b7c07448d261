#pragma once
// A fixed-rate thread that pets the systemd watchdog only while every stage's heartbeat is fresh enough:
// a stall (older than stall_ms) is logged and shown in STATUS= while the capture thread attempts recovery;
// once any stage is stalled past limit_ms the pings stop, so systemd restarts the service.
#include <atomic>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "base/clock.hpp"
#include "daemon/notifier.hpp"
#include "daemon/stage_health.hpp"

namespace rangesift::daemon {

struct WatchdogOptions {
  Nanos period_ns = 500'000'000;  // ping period
  Nanos stall_ns = 1'000'000'000;
  Nanos limit_ns = 5'000'000'000;
  Nanos status_period_ns = 1'000'000'000;
};

// What the watchdog decides from one look at the stages; a pure function so it is testable without threads.
struct Verdict {
  bool pet = true;
  std::vector<std::string> stalled;  // "colour (1.2 s)"
};
Verdict judge(const std::vector<StageView>& stages, const WatchdogOptions& o);

// One-line summary for STATUS=: fps per stage and drops, or what is stalled.
std::string status_line(const std::vector<StageView>& stages, const Verdict& v, std::uint64_t results);

class Watchdog {
 public:
  using StagesFn = std::function<std::vector<StageView>()>;
  using ResultsFn = std::function<std::uint64_t()>;
  Watchdog(WatchdogOptions o, Notifier& notifier, StagesFn stages, ResultsFn results);
  ~Watchdog();
  void start();
  void stop() noexcept;
  [[nodiscard]] std::uint64_t pets() const noexcept { return pets_.load(std::memory_order_relaxed); }

 private:
  void run();
  WatchdogOptions o_;
  Notifier& notifier_;
  StagesFn stages_;
  ResultsFn results_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> pets_{0};
  std::thread thread_;
};

}  // namespace rangesift::daemon
