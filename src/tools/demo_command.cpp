// `rangesift demo`: README command one. Starts rangesiftd on the demo configuration (synthetic cameras, posters
// textured with real photographs, the demo database built at build time), shows recognitions as they arrive and
// ends with a summary: fps per stage, drops, accuracy against the generator's ground truth, latency p50/p99.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "config/config.hpp"
#include "daemon/stage_options.hpp"
#include "daemon/status_server.hpp"
#include "db/database.hpp"
#include "net/protocol.hpp"
#include "net/udp.hpp"
#include "tools/commands.hpp"

extern char** environ;

namespace rangesift::tools {
namespace {

volatile sig_atomic_t g_interrupted = 0;
void on_sigint(int) { g_interrupted = 1; }

std::string find_daemon(const std::string& given) {
  if (!given.empty()) return given;
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec).parent_path();
  for (const auto& c :
       {self / "rangesiftd", self / ".." / "daemon" / "rangesiftd", self / ".." / "sbin" / "rangesiftd"}) {
    if (std::filesystem::exists(c, ec)) return c.lexically_normal().string();
  }
  return "rangesiftd";
}

// The value after "key": in the daemon's flat JSON (our own fixed format; no JSON library needed).
double json_number(const std::string& json, const std::string& key, std::size_t from = 0) {
  const auto pos = json.find("\"" + key + "\":", from);
  if (pos == std::string::npos) return -1;
  return std::atof(json.c_str() + pos + key.size() + 3);
}

}  // namespace

void register_demo(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("demo", "run rangesiftd on the demo scene and show what it recognises");
  struct Args {
    std::string config = RANGESIFT_DEMO_CONFIG;
    std::string daemon;
    double seconds = 20;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("-c,--config", a->config, "configuration to run")->capture_default_str();
  cmd->add_option("--seconds", a->seconds, "how long to run (Ctrl-C stops earlier)")->capture_default_str();
  cmd->add_option("--daemon", a->daemon, "path of rangesiftd (default: next to this binary)");
  cmd->add_flag("-q,--quiet", a->quiet, "only the summary");
  cmd->callback([a, &exit_code] {
    exit_code = 1;
    auto cfg = config::load_file(a->config, environ);
    if (!cfg) {
      std::fprintf(stderr, "rangesift demo: %s\n", cfg.error().message().c_str());
      exit_code = 2;
      return;
    }
    std::optional<db::Database> database;
    if (auto d = db::Database::open(cfg->search.database)) {
      database.emplace(std::move(*d));
    } else {
      std::fprintf(stderr, "rangesift demo: %s\n", d.error().message().c_str());
      return;
    }
    auto rx = net::Receiver::open(daemon::make_endpoint(*cfg));
    if (!rx) {
      std::fprintf(stderr, "rangesift demo: %s\n", rx.error().message().c_str());
      return;
    }
    const std::string daemon_path = find_daemon(a->daemon);
    std::vector<std::string> argv_s{daemon_path, "--config", a->config};
    std::vector<char*> argv;
    for (auto& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawnp(&pid, daemon_path.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
      std::fprintf(stderr, "rangesift demo: cannot start %s (use --daemon PATH)\n", daemon_path.c_str());
      return;
    }
    struct sigaction sa {};
    sa.sa_handler = on_sigint;
    sigaction(SIGINT, &sa, nullptr);
    std::printf("rangesift demo: rangesiftd (pid %d) on %s for %.0f s; Ctrl-C stops\n", pid, a->config.c_str(),
                a->seconds);

    const Nanos end = monotonic_ns() + static_cast<Nanos>(a->seconds * 1e9);
    std::uint8_t buf[2048];
    std::vector<Nanos> latencies;
    latencies.reserve(100000);
    std::map<std::string, Nanos> last_shown;
    std::uint64_t received = 0, recognised = 0;
    int status = 0;
    bool exited = false;
    while (!g_interrupted && monotonic_ns() < end) {
      if (waitpid(pid, &status, WNOHANG) == pid) {
        exited = true;
        break;
      }
      auto n = rx->receive(buf, 100);
      if (!n || *n == 0) continue;
      auto d = net::decode(std::span<const std::uint8_t>(buf, *n));
      if (!d) continue;
      const Nanos now = monotonic_ns();
      ++received;
      latencies.push_back(now - d->t_capture_ns);
      if (d->object_id < 0) continue;
      ++recognised;
      const std::string name(database->object_name(d->object_id));
      // One line per object per second keeps the stream readable at 15 fps x 6 objects.
      if (!a->quiet && now - last_shown[name] > 1'000'000'000) {
        last_shown[name] = now;
        std::printf("  %-10s at %4.2f m  votes %3u (runner-up %2u)  latency %5.1f ms  sid %llu\n", name.c_str(),
                    static_cast<double>(d->range_mm) / 1000, d->votes, d->runner_up_votes,
                    ns_to_ms(now - d->t_capture_ns), static_cast<unsigned long long>(d->sid));
        std::fflush(stdout);
      }
    }
    std::string json;
    if (!exited) {
      if (auto r = daemon::status_request(cfg->daemon.status_socket, "json")) json = *r;
      if (auto r = daemon::status_request(cfg->daemon.status_socket, "status")) {
        std::printf("\n%s", r->c_str());
      }
      kill(pid, SIGTERM);
      waitpid(pid, &status, 0);
    }
    std::printf("\nsummary\n");
    std::printf("  results received %llu, recognised %llu\n", static_cast<unsigned long long>(received),
                static_cast<unsigned long long>(recognised));
    if (!latencies.empty()) {
      std::sort(latencies.begin(), latencies.end());
      auto at = [&](double q) { return ns_to_ms(latencies[static_cast<std::size_t>(q * (latencies.size() - 1))]); };
      std::printf("  end-to-end latency (capture -> received): p50 %.1f ms, p99 %.1f ms\n", at(0.5), at(0.99));
    }
    if (!json.empty()) {
      const double seg = json_number(json, "gt_segments"), right = json_number(json, "gt_right");
      const double obj = json_number(json, "gt_objects"), obj_right = json_number(json, "gt_objects_right");
      std::printf("  accuracy vs ground truth: %.0f/%.0f segments right (%.1f %%), objects %.0f/%.0f (%.1f %%)\n",
                  right, seg, seg > 0 ? 100 * right / seg : 0.0, obj_right, obj, obj > 0 ? 100 * obj_right / obj : 0.0);
    }
    const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    std::printf("  rangesiftd %s\n", clean ? "stopped cleanly" : "failed (see its log above)");
    exit_code = clean && received > 0 ? 0 : 1;
  });
}

}  // namespace rangesift::tools
