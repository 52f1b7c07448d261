#include "daemon/watchdog.hpp"

#include <cstdio>

#include "base/log.hpp"
#include "base/thread.hpp"

namespace rangesift::daemon {

Verdict judge(const std::vector<StageView>& stages, const WatchdogOptions& o) {
  Verdict v;
  for (const auto& s : stages) {
    if (s.age_ns < 0 || s.age_ns <= o.stall_ns) continue;
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s (%.1f s)", s.name.c_str(), static_cast<double>(s.age_ns) * 1e-9);
    v.stalled.emplace_back(buf);
    if (s.age_ns > o.limit_ns) v.pet = false;
  }
  return v;
}

std::string status_line(const std::vector<StageView>& stages, const Verdict& v, std::uint64_t results) {
  std::string out;
  if (!v.stalled.empty()) {
    out = v.pet ? "stalled, recovering: " : "stalled past limit: ";
    for (std::size_t i = 0; i < v.stalled.size(); ++i) out += (i ? ", " : "") + v.stalled[i];
    out += "; ";
  }
  std::uint64_t drops = 0;
  char buf[64];
  for (const auto& s : stages) {
    if (s.source || s.name == "segment" || s.name == "broadcast") {
      std::snprintf(buf, sizeof buf, "%s %.1f fps, ", s.name.c_str(), s.perf.fps);
      out += buf;
    }
    drops += s.queue_drops + s.perf.drops;
  }
  std::snprintf(buf, sizeof buf, "%llu results, %llu drops", static_cast<unsigned long long>(results),
                static_cast<unsigned long long>(drops));
  out += buf;
  return out;
}

Watchdog::Watchdog(WatchdogOptions o, Notifier& notifier, StagesFn stages, ResultsFn results)
    : o_(o), notifier_(notifier), stages_(std::move(stages)), results_(std::move(results)) {}

Watchdog::~Watchdog() { stop(); }

void Watchdog::start() { thread_ = std::thread([this] { run(); }); }

void Watchdog::stop() noexcept {
  stop_.store(true, std::memory_order_relaxed);
  if (thread_.joinable()) thread_.join();
}

void Watchdog::run() {
  (void)set_current_thread_name("watchdog");
  Nanos next = monotonic_ns();
  Nanos next_status = next;
  bool was_stalled = false, was_past_limit = false;
  while (!stop_.load(std::memory_order_relaxed)) {
    const auto stages = stages_();
    const Verdict v = judge(stages, o_);
    if (v.pet) {
      notifier_.watchdog();
      pets_.fetch_add(1, std::memory_order_relaxed);
    }
    const bool stalled = !v.stalled.empty();
    const Nanos now = monotonic_ns();
    if (stalled != was_stalled || (!v.pet) != was_past_limit || now >= next_status) {
      const std::string line = status_line(stages, v, results_());
      notifier_.status(line);
      if (stalled && !was_stalled) RS_LOG(warning, "watchdog", "%s", line.c_str());
      if (!v.pet && !was_past_limit) RS_LOG(err, "watchdog", "stall past its limit: no more watchdog pings (%s)", line.c_str());
      if (!stalled && was_stalled) RS_LOG(notice, "watchdog", "every stage fresh again; watchdog pings resume");
      next_status = now + o_.status_period_ns;
    }
    was_stalled = stalled;
    was_past_limit = !v.pet;
    next += o_.period_ns;
    if (next < now) next = now;
    // Sleep in short steps so stop() is prompt.
    while (!stop_.load(std::memory_order_relaxed) && monotonic_ns() < next) {
      sleep_until_ns(std::min(next, monotonic_ns() + 20'000'000));
    }
  }
}

}  // namespace rangesift::daemon
