#include "daemon/daemon.hpp"

#include <signal.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string_view>

#include "base/log.hpp"
#include "camera/control_protocol.hpp"
#include "daemon/notifier.hpp"
#include "daemon/pipeline.hpp"
#include "daemon/reload.hpp"
#include "daemon/status_report.hpp"
#include "daemon/status_server.hpp"
#include "daemon/tap_bridge.hpp"
#include "daemon/watchdog.hpp"
#include "tap/tap_sink.hpp"

extern char** environ;

namespace rangesift::daemon {
namespace {

// Threads that libraries start before main() do not inherit that mask: OpenBLAS (loaded with OpenCV) starts one that
// blocks nothing. The kernel may hand a process-directed SIGTERM to it, and with the default action that ends the
// whole daemon by signal (no STOPPING=1, no clean stop) whenever the main thread is not inside sigtimedwait: during
// start-up, or while a reload is applied. So a handler is installed that only ever runs on such a foreign thread (the
// main thread blocks these signals, and sigtimedwait takes them without a handler): it sends the signal on to the
// main thread (tid == pid), where it stays pending until wait_signal() takes it.
// The original sender, which the forwarding replaces by ourselves (the RouDi check below needs it). A global
// because a signal handler can reach nothing else; lock-free, so async-signal-safe.
std::atomic<pid_t> forwarded_sender{0};

void forward_to_main_thread(int sig, siginfo_t* info, void*) {
  const int saved_errno = errno;
  forwarded_sender.store(info != nullptr ? info->si_pid : 0, std::memory_order_relaxed);
  ::syscall(SYS_tgkill, ::getpid(), ::getpid(), sig);
  errno = saved_errno;
}

void install_forwarding(const sigset_t& set) {
  struct sigaction sa {};
  sa.sa_sigaction = forward_to_main_thread;
  sa.sa_flags = SA_SIGINFO | SA_RESTART;
  sa.sa_mask = set;
  for (int sig : {SIGTERM, SIGINT, SIGHUP}) ::sigaction(sig, &sa, nullptr);
}

// Waits for SIGTERM/SIGINT/SIGHUP up to timeout_ns; 0 when none arrived. The signals are blocked in every thread of
// ours (set before any of them starts), so they are only ever taken here, synchronously.
int wait_signal(const sigset_t& set, Nanos timeout_ns, TapBridge* taps = nullptr) {
  const timespec ts{static_cast<time_t>(timeout_ns / 1'000'000'000), static_cast<long>(timeout_ns % 1'000'000'000)};
  siginfo_t info{};
  const int s = sigtimedwait(&set, &info, &ts);
  if (s > 0 && info.si_code == SI_TKILL && info.si_pid == ::getpid())
    info.si_pid = forwarded_sender.load(std::memory_order_relaxed);
  // A stopping RouDi SIGTERMs every process registered with it: that only ends the taps, not the daemon.
  if (s == SIGTERM && taps != nullptr && tap::is_roudi_process(info.si_pid)) {
    taps->sink().on_roudi_shutdown();
    return 0;
  }
  return s < 0 ? 0 : s;
}

void log_params(const char* what, const config::RuntimeParams& p) {
  RS_LOG(notice, "daemon", "%s: bins %d, reference distance %.0f mm, octaves %d, cutoff %d, min votes %d", what, p.bins,
         p.reference_distance_mm, p.octaves, p.cutoff, p.min_votes);
}

// How long a control request waits for the camera's capture thread (it polls between frames; a camera being
// recovered may take a while). The client (control_request) waits longer than this.
constexpr Nanos kCameraRequestNs = 3'000'000'000;

// The last SIGHUP's outcome, for the status reply (written by the main thread, read by the status thread).
class LastReload {
 public:
  void set(std::string line) {
    std::lock_guard lock(mu_);
    line_ = std::move(line);
  }
  std::string get() const {
    std::lock_guard lock(mu_);
    return line_;
  }

 private:
  mutable std::mutex mu_;
  std::string line_;
};

std::string number_reply(double v) {
  if (std::isnan(v)) return "ok\n";
  char buf[64];
  std::snprintf(buf, sizeof buf, "ok %.17g\n", v);
  return buf;
}

// "set <camera> <parameter> <value>" / "get <camera> <parameter>": applied by the camera's capture thread.
std::string camera_request(std::string_view req, Pipeline& pipeline) {
  CameraMailbox::Op op = CameraMailbox::Op::set;
  camera::SetRequest r;
  if (req.starts_with("get ")) {
    // Same grammar as set, with a dummy value.
    auto parsed = camera::parse_set_request("set " + std::string(req.substr(4)) + " 0");
    if (!parsed) return "error: request \"" + std::string(req) + "\": usage: get <camera> <parameter>\n";
    r = *parsed;
    op = CameraMailbox::Op::get;
  } else {
    auto parsed = camera::parse_set_request(req);
    if (!parsed) return "error: " + parsed.error().message() + "\n";
    r = *parsed;
  }
  auto v = pipeline.camera_request(r.camera, op, r.parameter, r.value, kCameraRequestNs);
  if (!v) {
    RS_LOG(warning, "control", "%s: %s", std::string(req).c_str(), v.error().message().c_str());
    return "error: " + v.error().message() + "\n";
  }
  if (op == CameraMailbox::Op::set)
    RS_LOG(notice, "control", "camera %s: %s = %g (read back: %g)", r.camera.c_str(), r.parameter.c_str(), r.value, *v);
  return number_reply(*v);
}

std::string handle_request(std::string_view req, Pipeline& pipeline, const Watchdog* wd, const LastReload& reload) {
  const std::uint64_t pets = wd ? wd->pets() : 0;
  if (req.empty() || req == "status") {
    std::string table = format_table(pipeline.stages(), pipeline.totals(), pipeline.params(), pets);
    if (const std::string last = reload.get(); !last.empty()) table += "last " + last + "\n";
    return table;
  }
  if (req == "reload") {
    const std::string last = reload.get();
    return last.empty() ? "no reload yet\n" : last + "\n";
  }
  if (req.starts_with("set ") || req.starts_with("get ")) return camera_request(req, pipeline);
  if (req == "json") return format_json(pipeline.stages(), pipeline.totals(), pipeline.params(), pets);
  if (req.starts_with("stall ")) {
    // "stall <camera> <ms>": a diagnostic for synthetic sources (the functional tests use it).
    const std::string rest(req.substr(6));
    const auto sp = rest.find(' ');
    if (sp == std::string::npos) return "error: usage: stall <camera> <ms>\n";
    const double ms = std::atof(rest.c_str() + sp + 1);
    auto st = pipeline.stall_camera(rest.substr(0, sp), ms_to_ns(ms));
    return st ? "ok\n" : "error: " + st.error().message() + "\n";
  }
  return "error: unknown request \"" + std::string(req) +
         "\" (status, json, reload, set <camera> <parameter> <value>, get <camera> <parameter>, stall <camera> <ms>)\n";
}

}  // namespace

int run(const std::string& config_path) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  install_forwarding(set);

  auto cfg = config::load_file(config_path, environ);
  if (!cfg) {
    std::fprintf(stderr, "rangesiftd: configuration rejected:\n%s\n", cfg.error().message().c_str());
    return 2;
  }
  // The file as it is in force, key by key: SIGHUP reports what changed against it.
  FlatToml running;
  if (auto flat = flatten_toml_file(config_path); flat) running = std::move(*flat);
  LastReload last_reload;
  std::uint64_t reloads = 0;
  auto notifier = make_notifier();
  const Nanos t_start = monotonic_ns();

  TapBridge taps(*cfg, tap_options_from_env());  // outlives the pipeline that calls it
  auto pipeline = Pipeline::create(*cfg, &taps);
  if (!pipeline) {
    RS_LOG(err, "daemon", "cannot build the pipeline: %s", pipeline.error().message().c_str());
    notifier->status("failed: " + pipeline.error().message());
    return 1;
  }
  Pipeline& p = **pipeline;
  taps.set_pipeline(&p);
  std::unique_ptr<Watchdog> watchdog;
  std::unique_ptr<StatusServer> status;
  if (!cfg->daemon.status_socket.empty()) {
    auto s = StatusServer::open(cfg->daemon.status_socket, [&p, &watchdog, &last_reload](std::string_view req) {
      return handle_request(req, p, watchdog.get(), last_reload);
    });
    if (!s) {
      RS_LOG(err, "daemon", "status socket: %s", s.error().message().c_str());
      return 1;
    }
    status = std::move(*s);
  }
  if (auto st = p.start(); !st) {
    RS_LOG(err, "daemon", "start-up failed: %s", st.error().message().c_str());
    p.stop();
    return 1;
  }
  if (status) status->start();

  // Start-up must complete (every stage ran, every camera delivered) within the deadline, or we give up loudly
  // rather than hang: systemd's TimeoutStartSec would catch it too, but this says which stage hung.
  bool hup_during_startup = false;  // a SIGHUP taken while waiting for the stages, applied once running
  const Nanos startup_deadline = t_start + ms_to_ns(cfg->daemon.startup_timeout_ms);
  while (!p.all_running()) {
    if (monotonic_ns() > startup_deadline) {
      const std::string missing = p.not_running();
      RS_LOG(err, "daemon", "start-up hung: %s did not run within %d ms", missing.c_str(),
             cfg->daemon.startup_timeout_ms);
      notifier->status("start-up hung: " + missing);
      p.stop();
      return 1;
    }
    const int s = wait_signal(set, 10'000'000, &taps);
    if (s == SIGTERM || s == SIGINT) {
      notifier->stopping();
      p.stop();
      return 0;
    }
    // Results may already flow (and a reload be asked for) before every stage runs: apply it once running.
    if (s == SIGHUP) hup_during_startup = true;
  }
  WatchdogOptions wo;
  const Nanos systemd_timeout = notifier->watchdog_timeout_ns();
  wo.period_ns = systemd_timeout > 0 ? systemd_timeout / 2
                                     : (cfg->watchdog.period_ms > 0 ? ms_to_ns(cfg->watchdog.period_ms) : 500'000'000);
  if (systemd_timeout > 0 && cfg->watchdog.period_ms > 0)
    wo.period_ns = std::min(wo.period_ns, ms_to_ns(cfg->watchdog.period_ms));
  wo.stall_ns = ms_to_ns(cfg->watchdog.stall_ms);
  wo.limit_ns = ms_to_ns(cfg->watchdog.limit_ms);
  wo.status_period_ns = ms_to_ns(cfg->daemon.status_period_ms);
  watchdog = std::make_unique<Watchdog>(
      wo, *notifier, [&p] { return p.stages(); }, [&p] { return p.totals().results; });
  notifier->ready();
  watchdog->start();
  RS_LOG(notice, "daemon", "running (%s), start-up took %.0f ms", config_path.c_str(),
         ns_to_ms(monotonic_ns() - t_start));
  log_params("runtime parameters", p.params());

  for (;;) {
    const int s = std::exchange(hup_during_startup, false) ? SIGHUP : wait_signal(set, 200'000'000, &taps);
    if (s == SIGTERM || s == SIGINT) {
      RS_LOG(notice, "daemon", "%s: stopping", s == SIGTERM ? "SIGTERM" : "SIGINT");
      break;
    }
    if (s == SIGHUP) {
      ReloadReport report;
      auto fresh = read_for_reload(config_path, environ);
      if (!fresh) {
        report.rejected = fresh.error().message();
        report.number = ++reloads;
        RS_LOG(err, "daemon", "SIGHUP: new configuration rejected, the running one stays in force:\n%s",
               report.rejected.c_str());
        last_reload.set(report.line());
        continue;
      }
      const ReloadPlan plan = plan_reload(running, fresh->flat, fresh->config);
      report = apply_reload(p, plan, fresh->config, kCameraRequestNs);
      report.number = ++reloads;
      running = in_force_after(running, fresh->flat, report);
      const std::string line = report.line();
      if (report.failed.empty() && report.restart.empty())
        RS_LOG(notice, "daemon", "SIGHUP: %s", line.c_str());
      else
        RS_LOG(warning, "daemon", "SIGHUP: %s", line.c_str());
      last_reload.set(line);
      log_params("SIGHUP: runtime parameters in force", p.params());
    }
  }
  notifier->stopping();
  watchdog->stop();
  if (status) status->stop();
  p.stop();
  RS_LOG(notice, "daemon", "stopped");
  return 0;
}

}  // namespace rangesift::daemon
