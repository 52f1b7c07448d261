// Round trips over DDS to `rangesift worker` processes vs the same work in this process, on loopback inside a private
// network namespace: segments to SIFT + search workers ([offload] remote) and a segment's descriptors to searchers
// ([offload] remote-search). Rows: on board (SIFT + search, SIFT only, search only); 1, 2 and 4 workers of each role;
// each with netem delays 0/5/20 ms on lo where the kernel has netem (rows it cannot shape are reported as such). Per
// row: sequential round trips (one in flight: latency p50/p99/max) and a pipelined run (2 in flight per worker: per
// second), as ratios to on board. Then the same rows with the workers in network namespaces of their own, each behind
// the userspace delay line (tests/support/delay_line, `--delay-line`; it stands in for netem, which this kernel
// lacks) at 0, 5 and 20 ms each way, on a bridge in the bench's namespace, and where off-loading starts to pay.
// `--transport`: only the pure transport rows (transport.hpp: SegmentSample ping-pong with an echo process, no work,
// beside issue 12's 230 KB reference); with `--shm` also over Cyclone's iceoryx shared memory (a RouDi is started
// for it when none runs). `--smoke`: a few transport round trips, then a few segments, 1 worker of
// each role, no shaping on lo, one namespace row at 5 ms (CTest bench_dds_smoke).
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
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "config/config.hpp"
#include "daemon/scene.hpp"
#include "daemon/stage_options.hpp"
#include "db/database.hpp"
#include "dds/worker_link.hpp"
#include "quantile.hpp"
#include "search/searcher.hpp"
#include "sift/sifter.hpp"
#include "transport.hpp"
#if RANGESIFT_BENCH_SHM
#include "tap/roudi.hpp"
#endif

extern char** environ;

namespace {

using rangesift::monotonic_ns;
using rangesift::Nanos;

struct Stats {
  double p50_ms = 0, p99_ms = 0, max_ms = 0, per_s = 0;
  double write_p50_ms = 0;  // of the dds_write alone (the sender's own cost)
  std::size_t n = 0, lost = 0;
};

Stats summarise(std::vector<Nanos> v, std::size_t lost, double per_s) {
  Stats s;
  s.n = v.size();
  s.lost = lost;
  s.per_s = per_s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.p50_ms = rangesift::bench::quantile_ms(v, 0.5);
  s.p99_ms = rangesift::bench::quantile_ms(v, 0.99);
  s.max_ms = static_cast<double>(v.back()) / 1e6;
  return s;
}

// Spawns `argv` with this process's environment (a worker's [dds] domain and interfaces are set in main()); stdout
// to `out` if given (the delay line's "ready"), else inherited; stderr to `err` if given, else inherited.
pid_t spawn(const std::vector<std::string>& argv, const std::string& out = {}, const std::string& err = "/dev/null") {
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (!out.empty()) posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (!err.empty()) posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

void stop(std::vector<pid_t>& pids) {
  for (pid_t p : pids)
    if (p > 0) kill(p, SIGTERM);
  for (pid_t p : pids)
    if (p > 0) waitpid(p, nullptr, 0);
  pids.clear();
}

int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

std::string slurp(const std::string& path) {
  std::string s;
  if (FILE* f = std::fopen(path.c_str(), "r")) {
    char buf[512];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s.append(buf, n);
    std::fclose(f);
  }
  return s;
}

// Worker namespaces behind delay lines: a bridge br0 in the bench's namespace (10.79.1.1/24); worker i's namespace
// has eth0 (10.79.1.(1+i)), the far end of a delay line whose near TAP (dbI) is a port of br0. Namespaces live for
// the bench; delay lines (and so the eth0s) per delay. Deleted in the destructor, also on an early return.
// A participant on `dds` and one link per role on it, as the daemon's offload stage opens them in "remote" and in
// "remote-search"; nullopt (the reason printed) if DDS refuses.
struct Links {
  std::shared_ptr<rangesift::dds::Participant> participant;
  std::optional<rangesift::dds::WorkerLink> segments, descriptors;
};
std::optional<Links> open_links(const rangesift::config::DdsSection& dds) {
  auto participant = rangesift::dds::Participant::open(dds);
  if (!participant) {
    std::fprintf(stderr, "bench_dds: %s\n", participant.error().message().c_str());
    return std::nullopt;
  }
  auto seg = rangesift::dds::WorkerLink::open(*participant, rangesift::dds::WorkerRole::sifter);
  auto desc = rangesift::dds::WorkerLink::open(*participant, rangesift::dds::WorkerRole::searcher);
  if (!seg || !desc) {
    std::fprintf(stderr, "bench_dds: %s\n", (!seg ? seg.error() : desc.error()).message().c_str());
    return std::nullopt;
  }
  Links l;
  l.participant = *participant;
  l.segments.emplace(std::move(*seg));
  l.descriptors.emplace(std::move(*desc));
  return l;
}

class Fleet {
 public:
  Fleet(std::string delay_line, int n)
      : line_(std::move(delay_line)), dir_("/tmp/bench_dds-" + std::to_string(getpid())) {
    std::filesystem::create_directories(dir_);
    ok_ = sh("ip link add br0 type bridge mcast_snooping 0") == 0 && sh("ip addr add 10.79.1.1/24 dev br0") == 0 &&
          sh("ip link set br0 up") == 0;
    for (int i = 1; ok_ && i <= n; ++i) {
      ns_.push_back("rsbd" + std::to_string(getpid() % 100000) + "w" + std::to_string(i));
      ok_ = sh("ip netns add " + ns_.back()) == 0 && sh("ip -n " + ns_.back() + " link set lo up") == 0;
    }
  }
  Fleet(const Fleet&) = delete;
  Fleet& operator=(const Fleet&) = delete;
  ~Fleet() {
    stop(lines_);
    for (auto& ns : ns_) sh("ip netns del " + ns);
    std::filesystem::remove_all(dir_);
  }
  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] const std::string& ns(int i) const { return ns_[static_cast<std::size_t>(i)]; }
  // (Re)starts every link with `delay_ms` each way; false if one is not up within 5 s.
  bool links(int delay_ms) {
    stop(lines_);
    for (std::size_t i = 0; i < ns_.size(); ++i) {
      const std::string tap = "db" + std::to_string(i + 1), out = dir_ + "/" + tap + ".out";
      lines_.push_back(spawn({line_, "--tap-a", tap, "--tap-b", "eth0", "--ns-b", ns_[i], "--delay-ms",
                              std::to_string(delay_ms), "--seed", std::to_string(i + 1)},
                             out, dir_ + "/" + tap + ".err"));
      const Nanos until = monotonic_ns() + 5'000'000'000;
      while (slurp(out).rfind("ready", 0) != 0 && monotonic_ns() < until) usleep(10'000);
      if (slurp(out).rfind("ready", 0) != 0 || sh("ip link set " + tap + " master br0") != 0 ||
          sh("ip -n " + ns_[i] + " addr add 10.79.1." + std::to_string(i + 2) + "/24 dev eth0") != 0) {
        std::fprintf(stderr, "bench_dds: delay line %s: %s\n", tap.c_str(), slurp(dir_ + "/" + tap + ".err").c_str());
        return false;
      }
    }
    return true;
  }

 private:
  std::string line_, dir_;
  bool ok_ = false;
  std::vector<std::string> ns_;
  std::vector<pid_t> lines_;
};

bool lo_up() { return unshare(CLONE_NEWNET) == 0 && std::system("ip link set lo up") == 0; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("bench_dds: segment and descriptor round trips over DDS to rangesift workers vs on board");
  std::string cli, config_path, delay_line;
  int segments = 200;
  bool smoke = false, transport = false, shm = false;
  app.add_option("--cli", cli, "path of the rangesift CLI (runs `rangesift worker`); required unless --transport");
  app.add_option("--config", config_path, "configuration (demo.toml): database, [sift], [search]; as --cli");
  app.add_option("--segments", segments, "segments per row");
  app.add_option("--delay-line", delay_line, "path of rangesift_delay_line: adds the rows with workers in namespaces");
  app.add_flag("--smoke", smoke, "a few transport round trips and segments, 1 worker of each role, no shaping");
  app.add_flag("--transport", transport, "only the transport rows: ping-pong with an echo process, no work");
  app.add_flag("--shm", shm,
               "with --transport or --smoke: also over Cyclone's iceoryx shared memory (starts a RouDi if none runs)");
  CLI11_PARSE(app, argc, argv);
  if (smoke) segments = 5;
  if (!transport && (cli.empty() || config_path.empty())) {
    std::fprintf(stderr, "bench_dds: --cli and --config are required unless --transport\n");
    return 2;
  }
  if (!lo_up()) {
    std::fprintf(stderr, "bench_dds: needs a private network namespace (root): %s\n", std::strerror(errno));
    return 1;
  }
  // First: the transport rows fork their echo processes before this process has any DDS entity or thread.
  if (transport || smoke) {
    rangesift::bench::TransportOptions topt =
        smoke ? rangesift::bench::TransportOptions{20, 50} : rangesift::bench::TransportOptions{};
    std::vector<pid_t> roudi;
    if (shm) {
#if RANGESIFT_BENCH_SHM
      // RouDi's socket and shared memory are the host's, not the network namespace's.
      if (!rangesift::tap::roudi_present()) {
        ::unlink("/tmp/roudi");  // a stale socket of a killed RouDi
        roudi.push_back(spawn({"/usr/bin/iox-roudi", "-c", RANGESIFT_BENCH_ROUDI_CONFIG, "-l", "warning"}, {}, {}));
        const Nanos until = monotonic_ns() + 10'000'000'000;
        while (!rangesift::tap::roudi_present() && monotonic_ns() < until) usleep(50'000);
        if (!rangesift::tap::roudi_present()) {
          std::fprintf(stderr, "bench_dds: iox-roudi -c %s did not come up within 10 s\n",
                       RANGESIFT_BENCH_ROUDI_CONFIG);
          stop(roudi);
          return 1;
        }
        std::printf("shm: started iox-roudi -c %s\n", RANGESIFT_BENCH_ROUDI_CONFIG);
      } else {
        std::printf("shm: using the RouDi already running (its mempools must hold a 230 KB sample)\n");
      }
      topt.shm = true;
#else
      std::fprintf(stderr, "bench_dds: --shm needs a build with iceoryx (RANGESIFT_WITH_ICEORYX)\n");
      return 2;
#endif
    }
    const int trc = rangesift::bench::run_transport(topt);
    stop(roudi);
    if (transport || trc != 0) return trc;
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
  std::vector<Nanos> local, local_sift, local_search;
  for (int i = 0; i < 5; ++i) {  // warm-up, as the workers get theirs
    (void)sifter.process(small, features);
    (void)searcher.process(features);
  }
  const Nanos l0 = monotonic_ns();
  for (int i = 0; i < segments; ++i) {
    const Nanos t0 = monotonic_ns();
    (void)sifter.process(small, features);
    const Nanos t1 = monotonic_ns();
    (void)searcher.process(features);
    const Nanos t2 = monotonic_ns();
    local.push_back(t2 - t0);
    local_sift.push_back(t1 - t0);
    local_search.push_back(t2 - t1);
  }
  const double l_s = static_cast<double>(monotonic_ns() - l0) / 1e9;
  const Stats on_board = summarise(local, 0, segments / l_s);
  const Stats on_board_sift = summarise(local_sift, 0, 0);
  const Stats on_board_search = summarise(local_search, 0, 0);

  auto links = open_links(cfg->dds);
  if (!links) return 1;
  rangesift::dds::SegmentSample seg;
  seg.width = static_cast<std::uint32_t>(small.cols);
  seg.height = static_cast<std::uint32_t>(small.rows);
  seg.box_w = small.cols;
  seg.box_h = small.rows;
  seg.pixels.assign(small.datastart, small.dataend);
  // The same segment's descriptors and keypoint positions, as the offload stage sends them in remote-search.
  (void)sifter.process(small, features);
  rangesift::dds::DescriptorSample desc;
  desc.box_w = small.cols;
  desc.box_h = small.rows;
  desc.count = static_cast<std::uint32_t>(features.size());
  desc.descriptors = features.descriptors;
  for (const auto& k : features.keypoints) {
    desc.xy.push_back(k.x);
    desc.xy.push_back(k.y);
  }
  std::uint64_t sid = 1;
  std::vector<rangesift::dds::Detection> answers;

  // Sends `n` samples round-robin over `ids`, at most `window` unanswered; a sample unanswered for 1 s counts lost.
  auto run = [&](rangesift::dds::WorkerLink& link, const std::vector<std::uint64_t>& ids, int n, int window) {
    const bool descriptors = link.role() == rangesift::dds::WorkerRole::searcher;
    std::vector<std::pair<std::uint64_t, Nanos>> flying;
    std::vector<Nanos> rtt, writes;
    std::size_t lost = 0;
    int sent = 0;
    const Nanos t_start = monotonic_ns();
    while (sent < n || !flying.empty()) {
      while (sent < n && static_cast<int>(flying.size()) < window) {
        const std::uint64_t worker = ids[static_cast<std::size_t>(sent) % ids.size()];
        const std::uint64_t this_sid = sid++;
        // Timed from before the write: dds_write of a fragmented sample can last as long as the remote work.
        const Nanos t_send = monotonic_ns();
        if (descriptors) {
          desc.sid = this_sid;
          desc.worker = worker;
          (void)link.send(desc);
        } else {
          seg.sid = this_sid;
          seg.worker = worker;
          (void)link.send(seg);
        }
        writes.push_back(monotonic_ns() - t_send);
        flying.emplace_back(this_sid, t_send);
        ++sent;
      }
      answers.clear();
      (void)link.take(answers, 2'000'000);
      const Nanos now = monotonic_ns();
      for (const auto& a : answers) {
        auto it = std::find_if(flying.begin(), flying.end(), [&](const auto& f) { return f.first == a.result.sid; });
        if (it == flying.end()) continue;
        rtt.push_back(now - it->second);
        flying.erase(it);
      }
      const auto gone =
          std::remove_if(flying.begin(), flying.end(), [&](const auto& f) { return now - f.second > 1'000'000'000; });
      lost += static_cast<std::size_t>(flying.end() - gone);
      flying.erase(gone, flying.end());
    }
    Stats st =
        summarise(rtt, lost, static_cast<double>(rtt.size()) / (static_cast<double>(monotonic_ns() - t_start) / 1e9));
    st.write_p50_ms = summarise(writes, 0, 0).p50_ms;
    return st;
  };

  std::printf(
      "segment %dx%d (%zu bytes); its %u descriptors: %zu bytes + %zu bytes of positions; %d per row; "
      "loopback in a private netns\n",
      small.cols, small.rows, seg.pixels.size(), desc.count, desc.descriptors.size(), desc.xy.size() * sizeof(float),
      segments);
  std::printf("%-34s %9s %9s %9s %11s %9s %6s %9s\n", "row", "p50 ms", "p99 ms", "max ms", "p50/board", "seg/s", "lost",
              "write ms");
  auto row = [&](const char* name, const Stats& st, double per_s, std::size_t lost) {
    std::printf("%-34s %9.2f %9.2f %9.2f %11.2f %9.1f %6zu %9.3f\n", name, st.p50_ms, st.p99_ms, st.max_ms,
                st.p50_ms / on_board.p50_ms, per_s, lost, st.write_p50_ms);
  };
  row("on board SIFT + search", on_board, on_board.per_s, 0);
  row("on board SIFT only", on_board_sift, 1e3 / on_board_sift.p50_ms, 0);
  row("on board search only", on_board_search, 1e3 / on_board_search.p50_ms, 0);
  const std::vector<int> counts = smoke ? std::vector<int>{1} : std::vector<int>{1, 2, 4};
  const std::vector<int> delays = smoke ? std::vector<int>{0} : std::vector<int>{0, 5, 20};
  int rc = 0;
  std::vector<Stats> seg_rows, desc_rows;  // netem 0 rows, per worker count
  for (rangesift::dds::WorkerLink* link : {&*links->segments, &*links->descriptors}) {
    const bool descriptors = link->role() == rangesift::dds::WorkerRole::searcher;
    // A worker's role is its file's [offload] mode; the spawned workers inherit this environment.
    if (descriptors) setenv("RANGESIFT__OFFLOAD__MODE", "\"remote-search\"", 1);
    std::vector<pid_t> pids;
    std::vector<std::uint64_t> ids;
    for (int w : counts) {
      while (static_cast<int>(pids.size()) < w)
        pids.push_back(spawn({cli, "worker", "--config", config_path, "--seconds", "900"}));
      const Nanos until = monotonic_ns() + 20'000'000'000;
      do {
        link->live_workers(ids);
        usleep(20'000);
      } while (static_cast<int>(ids.size()) < w && monotonic_ns() < until);
      if (static_cast<int>(ids.size()) < w) {
        std::fprintf(stderr, "bench_dds: %d %s not live after 20 s\n", w, descriptors ? "searchers" : "workers");
        rc = 1;
        break;
      }
      usleep(300'000);                                      // the writer matched to the new workers' readers too
      (void)run(*link, ids, std::min(segments, 5) * w, 1);  // warm-up, every worker
      for (int d : delays) {
        const bool shaped =
            d == 0 ||
            std::system(
                ("tc qdisc replace dev lo root netem delay " + std::to_string(d) + "ms >/dev/null 2>&1").c_str()) == 0;
        char name[64];
        std::snprintf(name, sizeof name, "%d %s, netem %d ms", w, descriptors ? "searcher(s) desc" : "worker(s) seg",
                      d);
        if (!shaped) {
          std::printf("%-34s (not run: this kernel has no netem qdisc)\n", name);
          continue;
        }
        const Stats seq = run(*link, ids, segments, 1);
        const Stats pipe = run(*link, ids, segments, 2 * w);
        row(name, seq, pipe.per_s, seq.lost + pipe.lost);
        if (d == 0) (descriptors ? desc_rows : seg_rows).push_back(seq);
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
    unsetenv("RANGESIFT__OFFLOAD__MODE");
  }
  // The same, with every worker in a namespace of its own behind a delay line (0 / 5 / 20 ms each way).
  struct NsRow {
    bool descriptors = false;
    int workers = 0, delay = 0;
    Stats seq;
    double per_s = 0;
  };
  std::vector<NsRow> ns_rows;
  if (!delay_line.empty()) {
    const int most = counts.back();
    Fleet fleet(delay_line, most);
    rangesift::config::DdsSection bridged = cfg->dds;
    bridged.domain_id = 42;
    bridged.interfaces = {"br0"};
    if (!fleet.ok()) {
      std::fprintf(stderr, "bench_dds: cannot build the worker namespaces and their bridge\n");
      return 1;
    }
    auto ns_links = open_links(bridged);
    if (!ns_links) return 1;
    // The workers (spawned through `ip netns exec`) inherit this environment: domain 42 on their eth0.
    setenv("RANGESIFT__DDS__DOMAIN_ID", "42", 1);
    setenv("RANGESIFT__DDS__INTERFACES", "[\"eth0\"]", 1);
    const std::vector<int> ns_delays = smoke ? std::vector<int>{5} : std::vector<int>{0, 5, 20};
    for (rangesift::dds::WorkerLink* link : {&*ns_links->segments, &*ns_links->descriptors}) {
      const bool descriptors = link->role() == rangesift::dds::WorkerRole::searcher;
      if (descriptors) setenv("RANGESIFT__OFFLOAD__MODE", "\"remote-search\"", 1);
      for (int d : ns_delays) {
        if (!fleet.links(d)) return 1;
        std::vector<pid_t> pids;
        std::vector<std::uint64_t> ids;
        for (int w : counts) {
          while (static_cast<int>(pids.size()) < w)
            pids.push_back(spawn({"/usr/sbin/ip", "netns", "exec", fleet.ns(static_cast<int>(pids.size())), cli,
                                  "worker", "--config", config_path, "--seconds", "900"}));
          const Nanos until = monotonic_ns() + 20'000'000'000;
          do {
            link->live_workers(ids);
            usleep(20'000);
          } while (static_cast<int>(ids.size()) < w && monotonic_ns() < until);
          char name[64];
          std::snprintf(name, sizeof name, "%d %s, ns + line %d ms", w,
                        descriptors ? "searcher(s) desc" : "worker(s) seg", d);
          if (static_cast<int>(ids.size()) < w) {
            std::printf("%-34s (not run: %zu of %d live after 20 s)\n", name, ids.size(), w);
            rc = 1;
            break;
          }
          usleep(300'000);
          (void)run(*link, ids, std::min(segments, 5) * w, 1);
          const Stats seq = run(*link, ids, segments, 1);
          const Stats pipe = run(*link, ids, segments, 2 * w);
          row(name, seq, pipe.per_s, seq.lost + pipe.lost);
          ns_rows.push_back({descriptors, w, d, seq, pipe.per_s});
          if (seq.n == 0) rc = 1;
        }
        stop(pids);
      }
      unsetenv("RANGESIFT__OFFLOAD__MODE");
    }
  }
  std::printf(
      "seg/s: pipelined, 2 in flight per worker (on board: one thread, back to back; SIFT/search only: "
      "1 / p50); write ms: p50 of the dds_write call alone, inside the round trip\n");
  // remote-search's segment latency is the on-board SIFT plus the descriptor round trip: side by side with the
  // segment round trip and with all on board.
  for (std::size_t i = 0; i < std::min(seg_rows.size(), desc_rows.size()); ++i) {
    const double rs = on_board_sift.p50_ms + desc_rows[i].p50_ms;
    std::printf(
        "%d worker(s), p50: remote-search (board SIFT %.2f + desc round trip %.2f) %.2f ms = %.2f x on board,"
        " %.2f x remote; desc/seg round trip %.2f\n",
        counts[i], on_board_sift.p50_ms, desc_rows[i].p50_ms, rs, rs / on_board.p50_ms, rs / seg_rows[i].p50_ms,
        desc_rows[i].p50_ms / seg_rows[i].p50_ms);
  }
  // Where off-loading starts to pay, per role and delay: the fewest workers whose end-to-end rate beats all on board
  // (segments: the pipelined rate; descriptors: the board still runs SIFT, so the lower of 1 / on-board SIFT p50 and
  // the pipelined descriptor rate), with the p50 latency ratio (descriptors: on-board SIFT + descriptor round trip).
  for (const bool descriptors : {false, true}) {
    for (int d : std::vector<int>{0, 5, 20}) {
      std::string line;
      int pays = 0;
      for (const NsRow& r : ns_rows) {
        if (r.descriptors != descriptors || r.delay != d) continue;
        const double board_rate = on_board.per_s;
        const double rate = descriptors ? std::min(1e3 / on_board_sift.p50_ms, r.per_s) : r.per_s;
        const double latency = descriptors ? on_board_sift.p50_ms + r.seq.p50_ms : r.seq.p50_ms;
        char buf[96];
        std::snprintf(buf, sizeof buf, " %d: rate %.2f x, p50 %.2f x;", r.workers, rate / board_rate,
                      latency / on_board.p50_ms);
        line += buf;
        if (pays == 0 && rate > board_rate) pays = r.workers;
      }
      if (line.empty()) continue;
      std::printf("ns + line %2d ms, %s vs on board:%s rate pays %s\n", d, descriptors ? "desc" : "seg ", line.c_str(),
                  pays > 0 ? ("from " + std::to_string(pays) + " worker(s)").c_str() : "at no count here");
    }
  }
  return rc;
}
