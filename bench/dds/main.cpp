// Segment round trip over DDS to `rangesift worker` processes vs the same SIFT + search in this process, on loopback
// inside a private network namespace. Rows: on board; 1 and 2 workers; each with netem delays 0/5/20 ms on lo where
// the kernel has netem (rows it cannot shape are reported as such). Per row: sequential round trips (one segment in
// flight: latency p50/p99/max) and a pipelined run (2 in flight per worker: segments per second), as ratios to on
// board. `--smoke`: a few segments, 1 worker, no shaping (CTest bench_dds_smoke).
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "config/config.hpp"
#include "daemon/scene.hpp"
#include "daemon/stage_options.hpp"
#include "db/database.hpp"
#include "dds/worker_link.hpp"
#include "search/searcher.hpp"
#include "sift/sifter.hpp"

extern char** environ;

namespace {

using rangesift::monotonic_ns;
using rangesift::Nanos;

struct Stats {
  double p50_ms = 0, p99_ms = 0, max_ms = 0, per_s = 0;
  std::size_t n = 0, lost = 0;
};

Stats summarise(std::vector<Nanos> v, std::size_t lost, double per_s) {
  Stats s;
  s.n = v.size();
  s.lost = lost;
  s.per_s = per_s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    return static_cast<double>(v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]) / 1e6;
  };
  s.p50_ms = at(0.5);
  s.p99_ms = at(0.99);
  s.max_ms = static_cast<double>(v.back()) / 1e6;
  return s;
}

// The worker inherits this process's environment ([dds] domain and interfaces set in main()).
pid_t spawn(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  if (posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

bool lo_up() { return unshare(CLONE_NEWNET) == 0 && std::system("ip link set lo up") == 0; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("bench_dds: segment round trip over DDS to rangesift workers vs on board");
  std::string cli, config_path;
  int segments = 200;
  bool smoke = false;
  app.add_option("--cli", cli, "path of the rangesift CLI (runs `rangesift worker`)")->required();
  app.add_option("--config", config_path, "configuration (demo.toml): database, [sift], [search]")->required();
  app.add_option("--segments", segments, "segments per row");
  app.add_flag("--smoke", smoke, "a few segments, 1 worker, no shaping");
  CLI11_PARSE(app, argc, argv);
  if (smoke) segments = 5;
  if (!lo_up()) {
    std::fprintf(stderr, "bench_dds: needs a private network namespace (root): %s\n", std::strerror(errno));
    return 1;
  }
  const std::string domain = "41";
  setenv("RANGESIFT__DDS__DOMAIN_ID", domain.c_str(), 1);
  setenv("RANGESIFT__DDS__INTERFACES", "[\"lo\"]", 1);
  auto cfg = rangesift::config::load_file(config_path, environ);
  if (!cfg) {
    std::fprintf(stderr, "bench_dds: %s\n", cfg.error().message().c_str());
    return 2;
  }
  auto database = rangesift::db::Database::open(cfg->search.database);
  if (!database) {
    std::fprintf(stderr, "bench_dds: search.database: %s\n", database.error().message().c_str());
    return 2;
  }
  // The graf poster as the demo camera sees it at about 2.4 m: a typical rescaled segment.
  auto bgr = rangesift::daemon::read_ppm(std::filesystem::path(config_path).parent_path().string() + "/demo/graf.ppm");
  if (!bgr) {
    std::fprintf(stderr, "bench_dds: %s\n", bgr.error().message().c_str());
    return 2;
  }
  cv::Mat grey, small;
  cv::cvtColor(*bgr, grey, cv::COLOR_BGR2GRAY);
  cv::resize(grey, small, cv::Size(140, 140 * grey.rows / grey.cols), 0, 0, cv::INTER_AREA);
  small = small.clone();

  const auto params = rangesift::config::runtime_params(*cfg);
  rangesift::sift::Sifter sifter(rangesift::daemon::make_sift_options(*cfg, params));
  rangesift::search::Searcher searcher(*database, rangesift::daemon::make_search_options(*cfg, params));
  rangesift::sift::Features features;
  std::vector<Nanos> local;
  for (int i = 0; i < 5; ++i) {  // warm-up, as the workers get theirs
    (void)sifter.process(small, features);
    (void)searcher.process(features);
  }
  const Nanos l0 = monotonic_ns();
  for (int i = 0; i < segments; ++i) {
    const Nanos t0 = monotonic_ns();
    (void)sifter.process(small, features);
    (void)searcher.process(features);
    local.push_back(monotonic_ns() - t0);
  }
  const Stats on_board = summarise(local, 0, segments / (static_cast<double>(monotonic_ns() - l0) / 1e9));

  auto participant = rangesift::dds::Participant::open(cfg->dds);
  if (!participant) {
    std::fprintf(stderr, "bench_dds: %s\n", participant.error().message().c_str());
    return 1;
  }
  auto link = rangesift::dds::WorkerLink::open(*participant);
  if (!link) {
    std::fprintf(stderr, "bench_dds: %s\n", link.error().message().c_str());
    return 1;
  }
  rangesift::dds::SegmentSample seg;
  seg.width = static_cast<std::uint32_t>(small.cols);
  seg.height = static_cast<std::uint32_t>(small.rows);
  seg.box_w = small.cols;
  seg.box_h = small.rows;
  seg.pixels.assign(small.datastart, small.dataend);
  std::uint64_t sid = 1;
  std::vector<rangesift::net::ResultDatagram> answers;

  // Sends `n` segments round-robin over `ids`, at most `window` unanswered; a segment unanswered for 1 s counts lost.
  auto run = [&](const std::vector<std::uint64_t>& ids, int n, int window) {
    std::vector<std::pair<std::uint64_t, Nanos>> flying;
    std::vector<Nanos> rtt;
    std::size_t lost = 0;
    int sent = 0;
    const Nanos t_start = monotonic_ns();
    while (sent < n || !flying.empty()) {
      while (sent < n && static_cast<int>(flying.size()) < window) {
        seg.sid = sid++;
        seg.worker = ids[static_cast<std::size_t>(sent) % ids.size()];
        (void)link->send(seg);
        flying.emplace_back(seg.sid, monotonic_ns());
        ++sent;
      }
      answers.clear();
      (void)link->take(answers, 2'000'000);
      const Nanos now = monotonic_ns();
      for (const auto& a : answers) {
        auto it = std::find_if(flying.begin(), flying.end(), [&](const auto& f) { return f.first == a.sid; });
        if (it == flying.end()) continue;
        rtt.push_back(now - it->second);
        flying.erase(it);
      }
      const auto gone =
          std::remove_if(flying.begin(), flying.end(), [&](const auto& f) { return now - f.second > 1'000'000'000; });
      lost += static_cast<std::size_t>(flying.end() - gone);
      flying.erase(gone, flying.end());
    }
    return summarise(rtt, lost,
                     static_cast<double>(rtt.size()) / (static_cast<double>(monotonic_ns() - t_start) / 1e9));
  };

  std::printf("segment %dx%d (%zu bytes), %d segments per row, on loopback in a private netns\n", small.cols,
              small.rows, seg.pixels.size(), segments);
  std::printf("%-28s %9s %9s %9s %11s %9s %6s\n", "row", "p50 ms", "p99 ms", "max ms", "p50/board", "seg/s", "lost");
  std::printf("%-28s %9.2f %9.2f %9.2f %11.2f %9.1f %6zu\n", "on board (this process)", on_board.p50_ms,
              on_board.p99_ms, on_board.max_ms, 1.0, on_board.per_s, std::size_t{0});
  std::vector<pid_t> pids;
  const int max_workers = smoke ? 1 : 2;
  const std::vector<int> delays = smoke ? std::vector<int>{0} : std::vector<int>{0, 5, 20};
  std::vector<std::uint64_t> ids;
  int rc = 0;
  for (int w = 1; w <= max_workers; ++w) {
    pids.push_back(spawn({cli, "worker", "--config", config_path, "--seconds", "600"}));
    const Nanos until = monotonic_ns() + 20'000'000'000;
    do {
      link->live_workers(ids);
      usleep(20'000);
    } while (static_cast<int>(ids.size()) < w && monotonic_ns() < until);
    if (static_cast<int>(ids.size()) < w) {
      std::fprintf(stderr, "bench_dds: worker %d not live after 20 s\n", w);
      rc = 1;
      break;
    }
    usleep(300'000);                           // the segments writer matched to the new worker's reader too
    (void)run(ids, std::min(segments, 5), 1);  // warm-up
    for (int d : delays) {
      const bool shaped =
          d == 0 ||
          std::system(
              ("tc qdisc replace dev lo root netem delay " + std::to_string(d) + "ms >/dev/null 2>&1").c_str()) == 0;
      char name[64];
      std::snprintf(name, sizeof name, "%d worker(s), netem %d ms", w, d);
      if (!shaped) {
        std::printf("%-28s (not run: this kernel has no netem qdisc)\n", name);
        continue;
      }
      const Stats seq = run(ids, segments, 1);
      const Stats pipe = run(ids, segments, 2 * w);
      std::printf("%-28s %9.2f %9.2f %9.2f %11.2f %9.1f %6zu\n", name, seq.p50_ms, seq.p99_ms, seq.max_ms,
                  seq.p50_ms / on_board.p50_ms, pipe.per_s, seq.lost + pipe.lost);
      if (seq.n == 0) rc = 1;
      if (d != 0) (void)std::system("tc qdisc del dev lo root >/dev/null 2>&1");
    }
  }
  for (pid_t p : pids) {
    if (p > 0) {
      kill(p, SIGTERM);
      waitpid(p, nullptr, 0);
    }
  }
  std::printf("seg/s: pipelined, 2 segments in flight per worker (on board: one thread, back to back)\n");
  return rc;
}
