// [offload] remote across "hosts": the test process is the robot's network namespace (a bridge br0, 10.79.0.1),
// each `rangesift worker` runs in a namespace of its own on a veth pair into that bridge (10.79.0.2, .3); all of it
// is created here and deleted in TearDown. rangesiftd runs in the robot's namespace with [offload] mode = "remote".
// The test also subscribes to the segments topic, so it sees exactly which segments went to which worker, runs our
// SIFT + search on each itself (the on-board result for that input) and compares with the UDP datagram of that SID.
// [offload] remote-search likewise with `rangesift worker`s as searchers: the test subscribes to the descriptors
// topic and searches each segment's descriptors itself.
// ShapedOffload shapes the worker links mid-run: netem on the veth pairs where the kernel has sch_netem; where it
// does not (this machine's), each veth pair is replaced by the userspace delay line (tests/support/delay_line: a TAP
// port of br0 <-> eth0 in the worker's namespace), bypassed until the test switches its 20 ms + 10 % loss on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <set>

#include "config/config.hpp"
#include "daemon/stage_options.hpp"
#include "daemon_harness.hpp"
#include "db/database.hpp"
#include "dds/descriptors.hpp"
#include "dds/detections.hpp"
#include "dds/segments.hpp"
#include "net/protocol.hpp"
#include "net/udp.hpp"
#include "netns.hpp"
#include "search/searcher.hpp"
#include "sift/sifter.hpp"
#include "support/eventually.hpp"

namespace rangesift::test {
namespace {

constexpr int kDeadlineMs = 300;
const std::string kIp = "/usr/sbin/ip";
const char* const kDelayLine = DELAY_LINE_PATH;

int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

// What the test sees from the robot's namespace: segments or descriptors on DDS (with their addressed worker) and
// UDP results.
struct Observer {
  struct Seen {
    dds::SegmentSample seg;
    Nanos at = 0;
  };
  struct SeenDescriptors {
    dds::DescriptorSample desc;
    Nanos at = 0;
  };
  struct Sent {
    std::uint64_t worker = 0;
    Nanos at = 0;  // first seen
  };
  std::map<std::uint64_t, Seen> segments;                         // by SID (remote)
  std::map<std::uint64_t, SeenDescriptors> descriptors;           // by SID (remote-search)
  std::map<std::uint64_t, Sent> sent;                             // by SID, either topic: first addressee
  std::map<std::uint64_t, std::vector<net::ResultDatagram>> udp;  // by SID: more than one = published twice
  std::optional<net::Receiver> rx;
  std::optional<dds::SegmentReader> reader;
  std::optional<dds::DescriptorReader> desc_reader;

  void pump(int ms) {
    const Nanos end = monotonic_ns() + static_cast<Nanos>(ms) * 1'000'000;
    std::vector<dds::SegmentSample> batch;
    std::vector<dds::DescriptorSample> desc_batch;
    std::array<std::uint8_t, 2048> buf{};
    while (monotonic_ns() < end) {
      for (int i = 0; i < 64; ++i) {
        auto n = rx->receive(buf, i == 0 ? 2 : 0);
        if (!n || *n == 0) break;
        auto dg = net::decode(std::span<const std::uint8_t>(buf.data(), *n));
        if (dg) udp[dg->sid].push_back(*dg);
      }
      if (reader && reader->take(batch, 1'000'000)) {
        for (auto& s : batch) {
          sent.try_emplace(s.sid, Sent{s.worker, monotonic_ns()});
          segments.try_emplace(s.sid, Seen{std::move(s), monotonic_ns()});
        }
      }
      if (desc_reader && desc_reader->take(desc_batch, 1'000'000)) {
        for (auto& s : desc_batch) {
          sent.try_emplace(s.sid, Sent{s.worker, monotonic_ns()});
          descriptors.try_emplace(s.sid, SeenDescriptors{std::move(s), monotonic_ns()});
        }
      }
    }
  }
  // SIDs sent before `until` without exactly one UDP result.
  [[nodiscard]] std::vector<std::uint64_t> unanswered(Nanos until) const {
    std::vector<std::uint64_t> out;
    for (const auto& [sid, s] : sent) {
      auto it = udp.find(sid);
      if (s.at < until && (it == udp.end() || it->second.size() != 1)) out.push_back(sid);
    }
    return out;
  }
  [[nodiscard]] std::size_t duplicated() const {
    return static_cast<std::size_t>(
        std::count_if(udp.begin(), udp.end(), [](const auto& kv) { return kv.second.size() > 1; }));
  }
};

class Offload : public ::testing::Test {
 protected:
  // [offload] mode of the daemon and of the workers' files: "remote" (SIFT + search workers) or "remote-search".
  std::string mode_ = "remote";
  std::map<std::string, std::string> extra_env_;   // for the daemon and the workers alike
  std::map<std::string, std::string> daemon_env_;  // for the daemon only (after extra_env_)

  void SetUp() override {
    if (!dds::available()) GTEST_SKIP() << "built without Cyclone DDS";
    if (!rangesift::testing::enter_private_netns()) GTEST_SKIP() << "no private network namespace";
    const std::string tag = std::to_string(::getpid() % 100000);
    std::string cmd =
        "set -e; ip link add br0 type bridge mcast_snooping 0; ip addr add 10.79.0.1/24 dev br0; ip link set br0 up";
    if (sh("sh -c '" + cmd + "'") != 0) GTEST_SKIP() << "cannot build the bridge: " << cmd;
    // Links to be shaped: veth + netem where the kernel has sch_netem; else the userspace delay line (two TAP devices,
    // tests/support/delay_line) in place of each veth pair; else veth + tbf (shape_links()).
    if (shaped_links_ && sh("tc qdisc add dev br0 root netem delay 1ms") == 0) {
      sh("tc qdisc del dev br0 root");
      links_ = Links::veth_netem;
    } else if (shaped_links_ && ::access(kDelayLine, X_OK) == 0 && ::access("/dev/net/tun", R_OK | W_OK) == 0) {
      links_ = Links::delay_line;
    } else {
      links_ = shaped_links_ ? Links::veth_tbf : Links::veth;
    }
    cmd = "set -e";
    for (int i = 1; i <= 2; ++i) {
      const std::string ns = "rsoff" + tag + "w" + std::to_string(i), v = "vb" + std::to_string(i);
      namespaces_.push_back(ns);
      cmd += "; ip netns add " + ns + "; ip -n " + ns + " link set lo up";
      if (links_ != Links::delay_line)
        cmd += "; ip link add " + v + " type veth peer name eth0 netns " + ns + "; ip -n " + ns + " link set eth0 up";
    }
    if (sh("sh -c '" + cmd + "'") != 0) GTEST_SKIP() << "cannot build the worker namespaces: " << cmd;
    dir_ = temp_dir("dds-offload");
    for (int i = 1; i <= 2; ++i) {
      const std::string ns = namespaces_[static_cast<std::size_t>(i - 1)], v = "vb" + std::to_string(i);
      if (links_ == Links::delay_line) {
        // vbN here (a bridge port) <-> eth0 in the worker's namespace; forwarding untouched until shape_links().
        const std::string out = dir_ + "/dl" + std::to_string(i) + ".out";
        delay_lines_.push_back(std::make_unique<Subprocess>(
            std::vector<std::string>{kDelayLine, "--tap-a", v, "--tap-b", "eth0", "--ns-b", ns, "--delay-ms", "20",
                                     "--loss", "0.1", "--seed", std::to_string(i), "--bypass"},
            std::map<std::string, std::string>{}, out, dir_ + "/dl" + std::to_string(i) + ".err"));
        delay_line_out_.push_back(out);
        ASSERT_TRUE(eventually([&] { return read_file(out).starts_with("ready"); }, 5000))
            << read_file(dir_ + "/dl" + std::to_string(i) + ".err");
      }
      cmd = "set -e; ip link set " + v + " master br0; ip link set " + v + " up; ip -n " + ns + " addr add 10.79.0." +
            std::to_string(1 + i) + "/24 dev eth0";
      ASSERT_EQ(sh("sh -c '" + cmd + "'"), 0) << cmd;
    }
  }
  void TearDown() override {
    workers_.clear();      // killed before their namespaces go
    delay_lines_.clear();  // and their TAP devices with them
    for (const auto& ns : namespaces_) sh(kIp + " netns del " + ns);
  }

  // Shapes the daemon <-> worker links (both directions); a description of how, empty if it could not.
  std::string shape_links() {
    auto tc = [&](const std::string& q) {
      bool ok = sh("tc qdisc add dev vb1 root " + q) == 0 && sh("tc qdisc add dev vb2 root " + q) == 0;
      for (const auto& ns : namespaces_)
        ok = ok && sh(kIp + " netns exec " + ns + " tc qdisc add dev eth0 root " + q) == 0;
      return ok;
    };
    switch (links_) {
      case Links::veth_netem:
        return tc("netem delay 20ms loss 10%") ? "netem delay 20ms loss 10%" : "";
      case Links::delay_line: {
        for (auto& d : delay_lines_) d->signal(SIGUSR1);
        for (auto& out : delay_line_out_)
          if (!eventually([&] { return read_file(out).find("shaping on") != std::string::npos; }, 2000)) return "";
        return "delay line (no sch_netem) 20 ms, loss 10 %";
      }
      default:
        return tc("tbf rate 200kbit burst 4kb latency 100ms") ? "tbf rate 200kbit burst 4kb latency 100ms" : "";
    }
  }

  // The daemon's configuration and environment; domain per test so that nothing of another test is seen.
  void start_daemon(int domain) {
    run_.emplace("offload", 9);
    domain_ = domain;
    run_->env["RANGESIFT__OFFLOAD__MODE"] = "\"" + mode_ + "\"";
    for (auto& [k, v] : extra_env_) run_->env[k] = v;
    for (auto& [k, v] : daemon_env_) run_->env[k] = v;
    run_->env["RANGESIFT__OFFLOAD__DEADLINE_MS"] = std::to_string(kDeadlineMs);
    run_->env["RANGESIFT__DDS__DOMAIN_ID"] = std::to_string(domain);
    run_->env["RANGESIFT__DDS__INTERFACES"] = "[\"br0\"]";
    std::vector<std::string> env_text;
    for (auto& [k, v] : run_->env) env_text.push_back(k + "=" + v);
    std::vector<char*> envp;
    for (auto& e : env_text) envp.push_back(e.data());
    envp.push_back(nullptr);
    auto cfg = config::load_file(kDemoConfig, envp.data());
    ASSERT_TRUE(cfg) << cfg.error().message();
    const bool search_only = mode_ == "remote-search";
    ASSERT_EQ(cfg->offload.mode, search_only ? config::OffloadMode::remote_search : config::OffloadMode::remote);
    cfg_ = *cfg;
    auto rx = net::Receiver::open(daemon::make_endpoint(*cfg));
    ASSERT_TRUE(rx) << rx.error().message();
    obs_.rx.emplace(std::move(*rx));
    auto participant = dds::Participant::open(cfg->dds);
    ASSERT_TRUE(participant) << participant.error().message();
    participant_ = *participant;
    if (search_only) {
      auto reader = dds::DescriptorReader::open(*participant, std::string(dds::kDescriptorsTopic));
      ASSERT_TRUE(reader) << reader.error().message();
      obs_.desc_reader.emplace(std::move(*reader));
    } else {
      auto reader = dds::SegmentReader::open(*participant, std::string(dds::kSegmentsTopic));
      ASSERT_TRUE(reader) << reader.error().message();
      obs_.reader.emplace(std::move(*reader));
    }
    daemon_.emplace(std::vector<std::string>{kDaemon, "--config", kDemoConfig}, run_->env, run_->dir + "/d.out",
                    run_->dir + "/d.err");
  }
  // Worker `i` (1, 2) in its namespace; returns its index in workers_.
  std::size_t start_worker(int i) {
    // The worker's role is its own file's [offload] mode: the daemon's.
    std::map<std::string, std::string> env{{"RANGESIFT__DDS__DOMAIN_ID", std::to_string(domain_)},
                                           {"RANGESIFT__DDS__INTERFACES", "[\"eth0\"]"},
                                           {"RANGESIFT__OFFLOAD__MODE", "\"" + mode_ + "\""}};
    for (auto& [k, v] : extra_env_) env[k] = v;
    const std::string err = dir_ + "/w" + std::to_string(workers_.size()) + ".err";
    workers_.push_back(std::make_unique<Subprocess>(
        std::vector<std::string>{kIp, "netns", "exec", namespaces_[static_cast<std::size_t>(i - 1)], kCli, "worker",
                                 "--config", kDemoConfig, "--seconds", "90"},
        env, dir_ + "/w.out", err));
    worker_err_.push_back(err);
    return workers_.size() - 1;
  }
  // The id a worker prints at start-up ("id %016llx"), 0 if not yet.
  std::uint64_t worker_id(std::size_t w) const {
    const std::string e = read_file(worker_err_[w]);
    const auto pos = e.find(" id ");
    return pos == std::string::npos ? 0 : std::strtoull(e.c_str() + pos + 4, nullptr, 16);
  }
  double stat(const std::string& key) { return json_number(status(run_->socket), key); }
  std::string diagnostics() {
    std::string s = "daemon:\n" + read_file(run_->dir + "/d.err");
    for (auto& e : worker_err_) s += "\n" + e + ":\n" + read_file(e);
    return s;
  }
  void killed_workers_case(int domain);
  void stop_daemon() {
    daemon_->signal(SIGTERM);
    EXPECT_EQ(daemon_->wait(5000), 0) << diagnostics();
  }

  enum class Links { veth, veth_netem, delay_line, veth_tbf };
  bool shaped_links_ = false;  // set by a fixture whose test shapes the links (SetUp picks how)
  Links links_ = Links::veth;
  std::vector<std::unique_ptr<Subprocess>> delay_lines_;
  std::vector<std::string> delay_line_out_;
  std::vector<std::string> namespaces_;
  std::shared_ptr<dds::Participant> participant_;  // the observer's (one per domain and process)
  std::string dir_;
  int domain_ = 0;
  std::optional<DaemonRun> run_;
  config::Config cfg_;
  Observer obs_;
  std::optional<Subprocess> daemon_;
  std::vector<std::unique_ptr<Subprocess>> workers_;
  std::vector<std::string> worker_err_;
};

TEST_F(Offload, TwoWorkersShareTheSegmentsAndAnswerAsOnBoardProcessing) {
  ASSERT_NO_FATAL_FAILURE(start_daemon(31));
  start_worker(1);
  start_worker(2);
  ASSERT_TRUE(eventually([&] { return stat("offload_workers") == 2; }, 20000)) << diagnostics();
  obs_.pump(6000);
  const std::string json = status(run_->socket);
  stop_daemon();

  auto database = db::Database::open(cfg_.search.database);
  ASSERT_TRUE(database) << database.error().message();
  const config::RuntimeParams params = config::runtime_params(cfg_);
  sift::Sifter sifter(daemon::make_sift_options(cfg_, params));
  search::Searcher searcher(*database, daemon::make_search_options(cfg_, params));
  std::set<std::uint64_t> addressed;
  std::size_t compared = 0, differing = 0;
  sift::Features features;
  for (auto& [sid, s] : obs_.segments) {
    addressed.insert(s.seg.worker);
    auto it = obs_.udp.find(sid);
    if (it == obs_.udp.end()) continue;
    const net::ResultDatagram& d = it->second.front();
    const cv::Mat img(static_cast<int>(s.seg.height), static_cast<int>(s.seg.width), CV_8UC1, s.seg.pixels.data());
    if (!sifter.process(img, features)) features.clear();
    net::ResultDatagram ref;
    if (auto rec = searcher.process(features)) {
      ref.object_id = rec->object_id;
      ref.runner_up_id = rec->runner_up_id;
      ref.votes = rec->votes;
      ref.runner_up_votes = rec->runner_up_votes;
    }
    ++compared;
    const bool same = d.object_id == ref.object_id && d.runner_up_id == ref.runner_up_id && d.votes == ref.votes &&
                      d.runner_up_votes == ref.runner_up_votes && d.descriptors == features.size() &&
                      d.box_x == s.seg.box_x && d.box_w == s.seg.box_w && d.frame_id == s.seg.frame_id;
    if (!same) {
      ++differing;
      ADD_FAILURE() << "sid " << sid << ": datagram object " << d.object_id << " votes " << d.votes << " descriptors "
                    << d.descriptors << ", on board object " << ref.object_id << " votes " << ref.votes
                    << " descriptors " << features.size();
    }
  }
  EXPECT_GE(compared, 20u) << json << diagnostics();
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(addressed.size(), 2u) << "both workers got segments (least-loaded)";
  EXPECT_FALSE(addressed.contains(0));
  EXPECT_EQ(obs_.duplicated(), 0u);
  EXPECT_GT(json_number(json, "offload_results"), 0) << json;
  EXPECT_EQ(json_number(json, "offload_send_failures"), 0) << json;
  std::printf("%zu segments seen on DDS, %zu compared with on-board processing; %s\n", obs_.segments.size(), compared,
              json.substr(json.find("\"offload_workers\"")).substr(0, 200).c_str());
}

// One worker killed mid-run: no segment without its one result beyond deadline + lease; all killed: on board, same
// daemon; a new worker: segments go out again. For either mode (the fixture's mode_).
void Offload::killed_workers_case(int domain) {
  ASSERT_NO_FATAL_FAILURE(start_daemon(domain));
  const std::size_t w1 = start_worker(1);
  const std::size_t w2 = start_worker(2);
  ASSERT_TRUE(eventually([&] { return stat("offload_workers") == 2; }, 20000)) << diagnostics();
  obs_.pump(2000);
  const std::uint64_t id1 = worker_id(w1);
  ASSERT_NE(id1, 0u) << diagnostics();

  // One worker killed (no goodbye: its segments in flight are answered by nobody).
  workers_[w1]->signal(SIGKILL);
  const Nanos kill1 = monotonic_ns();
  obs_.pump(3000);
  EXPECT_EQ(stat("offload_workers"), 1) << "lease 1 s";
  std::size_t to_killed = 0;
  for (auto& [sid, s] : obs_.sent) to_killed += s.worker == id1 && s.at < kill1 ? 1 : 0;
  EXPECT_GT(to_killed, 0u);
  // Every segment sent up to deadline + lease + slack before now has its one result.
  auto lost = obs_.unanswered(monotonic_ns() - 1'500'000'000);
  EXPECT_TRUE(lost.empty()) << lost.size() << " segments unanswered, first sid " << (lost.empty() ? 0 : lost[0]) << "\n"
                            << diagnostics();

  // All workers gone: on board, same daemon.
  workers_[w2]->signal(SIGKILL);
  ASSERT_TRUE(eventually([&] { return stat("offload_workers") == 0; }, 5000)) << diagnostics();
  const double results0 = stat("results");
  obs_.pump(2500);
  EXPECT_GT(stat("results"), results0 + 10) << "on board after the last worker went";
  lost = obs_.unanswered(monotonic_ns());
  EXPECT_TRUE(lost.empty()) << lost.size() << " segments unanswered after both workers were killed";

  // A worker comes back: segments go out again, still without a restart.
  const double sent0 = stat("offload_sent");
  start_worker(1);
  ASSERT_TRUE(eventually([&] { return stat("offload_workers") == 1; }, 20000)) << diagnostics();
  // Discovery of the new worker's segment reader can lag its liveliness (segments sent before the match are lost
  // and re-sent on board after the deadline), so allow it time; a stalled offload stage still fails here.
  EXPECT_TRUE(eventually([&] { return stat("offload_results") > 0 && stat("offload_sent") > sent0 + 5; }, 20000))
      << "offload_sent " << stat("offload_sent") << " (was " << sent0 << "), offload_results "
      << stat("offload_results") << "\n"
      << status(run_->socket) << "\n"
      << diagnostics();
  obs_.pump(1500);
  EXPECT_EQ(obs_.duplicated(), 0u);
  const std::string json = status(run_->socket);
  EXPECT_TRUE(daemon_->running());
  stop_daemon();
  std::printf("%s: %zu segments seen (%zu to the first killed worker); %s\n", mode_.c_str(), obs_.sent.size(),
              to_killed, json.substr(json.find("\"offload_workers\"")).substr(0, 200).c_str());
}

TEST_F(Offload, KilledWorkersLoseNoSegmentAndTheBoardTakesOverWithoutRestart) { killed_workers_case(32); }

// A worker that stalls (SIGSTOP) past its lease is dropped like a dead one; once it runs again (SIGCONT) it is
// live again and gets segments, without a restart of either side.
TEST_F(Offload, StalledWorkerIsDroppedAndUsedAgainOnceItResumes) {
  ASSERT_NO_FATAL_FAILURE(start_daemon(37));
  const std::size_t w = start_worker(1);
  ASSERT_TRUE(eventually([&] { return stat("offload_workers") == 1 && stat("offload_results") > 0; }, 20000))
      << diagnostics();
  workers_[w]->signal(SIGSTOP);
  EXPECT_TRUE(eventually([&] { return stat("offload_workers") == 0; }, 5000)) << "lease 1 s\n" << diagnostics();
  const double on_board = stat("results");
  obs_.pump(1000);
  EXPECT_GT(stat("results"), on_board) << "on board while the worker is stopped";
  workers_[w]->signal(SIGCONT);
  EXPECT_TRUE(eventually([&] { return stat("offload_workers") == 1; }, 10000)) << diagnostics();
  const double results0 = stat("offload_results");
  EXPECT_TRUE(eventually([&] { return stat("offload_results") > results0 + 5; }, 10000)) << status(run_->socket) << "\n"
                                                                                         << diagnostics();
  obs_.pump(500);
  EXPECT_EQ(obs_.duplicated(), 0u);
  stop_daemon();
}

// The links shaped mid-run: netem delay 20 ms + 10 % loss where the kernel has it, else the same through the userspace
// delay line (this machine's kernel has no sch_netem), else a 200 kbit/s token bucket.
class ShapedOffload : public Offload {
 protected:
  ShapedOffload() { shaped_links_ = true; }
};

TEST_F(ShapedOffload, ShapedLinksDoNotStallTheOnboardPipeline) {
  ASSERT_NO_FATAL_FAILURE(start_daemon(33));
  start_worker(1);
  start_worker(2);
  ASSERT_TRUE(eventually([&] { return stat("offload_workers") == 2; }, 20000)) << diagnostics();
  auto counters = [&] {
    const std::string j = status(run_->socket);
    return std::array<double, 3>{stage_number(j, "fusion", "cycles"), json_number(j, "results"),
                                 json_number(j, "offload_results")};
  };
  const auto a0 = counters();
  obs_.pump(2000);
  const auto a1 = counters();
  const std::string shaping = shape_links();
  ASSERT_FALSE(shaping.empty()) << "cannot shape the links";
  const auto b0 = counters();
  obs_.pump(3000);
  const auto b1 = counters();
  const std::string json = status(run_->socket);
  EXPECT_TRUE(daemon_->running());
  stop_daemon();
  const double fusion_before = (a1[0] - a0[0]) / 2, fusion_shaped = (b1[0] - b0[0]) / 3;
  const double results_before = (a1[1] - a0[1]) / 2, results_shaped = (b1[1] - b0[1]) / 3;
  // Fusion (capture pairs) keeps its rate; results keep coming (on board where the link cannot carry them).
  EXPECT_GT(fusion_shaped, 0.5 * fusion_before) << json;
  EXPECT_GT(results_shaped, 0.25 * results_before) << json;
  EXPECT_EQ(obs_.duplicated(), 0u);
  std::string lines;
  if (links_ == Links::delay_line) {
    // The shaping really happened: frames were delayed through and lost on the way.
    std::uint64_t lost = 0, forwarded = 0;
    for (auto& d : delay_lines_) d->signal(SIGTERM);
    for (std::size_t i = 0; i < delay_lines_.size(); ++i) {
      EXPECT_EQ(delay_lines_[i]->wait(5000), 0);
      const std::string err = read_file(dir_ + "/dl" + std::to_string(i + 1) + ".err");
      lines += err;
      for (const char* dir : {"a->b", "b->a"}) {
        const auto pos = err.find(dir);
        ASSERT_NE(pos, std::string::npos) << err;
        unsigned long long f = 0, l = 0;
        ASSERT_EQ(std::sscanf(err.c_str() + err.find("forwarded", pos), "forwarded %llu, lost %llu", &f, &l), 2) << err;
        forwarded += f;
        lost += l;
      }
    }
    EXPECT_GT(forwarded, 0u) << lines;
    EXPECT_GT(lost, 0u) << lines;
    EXPECT_GT(b1[2], b0[2]) << "some results still come back from the workers over the shaped links\n" << lines;
  }
  std::printf("%s: fusion %.1f -> %.1f /s, results %.1f -> %.1f /s, offload results %.1f -> %.1f /s; %s\n%s",
              shaping.c_str(), fusion_before, fusion_shaped, results_before, results_shaped, (a1[2] - a0[2]) / 2,
              (b1[2] - b0[2]) / 3, json.substr(json.find("\"offload_workers\"")).substr(0, 200).c_str(), lines.c_str());
}

// [offload] remote-search: SIFT on board, descriptors to `rangesift worker`s whose files say "remote-search"
// (searchers). The geometry check is on, so the keypoint positions that travel with the descriptors matter too.
class RemoteSearch : public Offload {
 protected:
  RemoteSearch() {
    mode_ = "remote-search";
    extra_env_["RANGESIFT__SEARCH__VERIFY_GEOMETRY"] = "true";
  }
};

TEST_F(RemoteSearch, TwoSearchersAnswerAsOnBoardSearchOfTheSameDescriptors) {
  ASSERT_NO_FATAL_FAILURE(start_daemon(35));
  ASSERT_TRUE(cfg_.search.verify_geometry);
  start_worker(1);
  start_worker(2);
  ASSERT_TRUE(eventually([&] { return stat("offload_workers") == 2; }, 20000)) << diagnostics();
  obs_.pump(6000);
  const std::string json = status(run_->socket);
  stop_daemon();

  auto database = db::Database::open(cfg_.search.database);
  ASSERT_TRUE(database) << database.error().message();
  search::Searcher searcher(*database, daemon::make_search_options(cfg_, config::runtime_params(cfg_)));
  std::set<std::uint64_t> addressed;
  std::size_t compared = 0, differing = 0, recognised = 0, with_descriptors = 0;
  sift::Features features;
  for (auto& [sid, s] : obs_.descriptors) {
    const dds::DescriptorSample& in = s.desc;
    addressed.insert(in.worker);
    ASSERT_EQ(in.descriptors.size(), std::size_t{in.count} * sift::kDescriptorBytes);
    ASSERT_EQ(in.xy.size(), std::size_t{in.count} * 2);
    auto it = obs_.udp.find(sid);
    if (it == obs_.udp.end()) continue;
    const net::ResultDatagram& d = it->second.front();
    // The on-board search of the very descriptors (and positions) that went out.
    features.clear();
    features.descriptors = in.descriptors;
    features.keypoints.resize(in.count);
    for (std::size_t k = 0; k < in.count; ++k) {
      features.keypoints[k].x = in.xy[2 * k];
      features.keypoints[k].y = in.xy[2 * k + 1];
    }
    auto rec = searcher.process(features);
    ASSERT_TRUE(rec) << rec.error().message();
    ++compared;
    recognised += rec->object_id >= 0 ? 1 : 0;
    with_descriptors += in.count > 0 ? 1 : 0;
    const bool same = d.object_id == rec->object_id && d.runner_up_id == rec->runner_up_id && d.votes == rec->votes &&
                      d.runner_up_votes == rec->runner_up_votes && d.descriptors == in.count &&
                      ((d.flags & net::kRecognised) != 0) == (rec->object_id >= 0) &&
                      (d.flags & net::kGeometryChecked) != 0 && d.box_x == in.box_x && d.box_w == in.box_w &&
                      d.frame_id == in.frame_id;
    if (!same) {
      ++differing;
      ADD_FAILURE() << "sid " << sid << ": datagram object " << d.object_id << " votes " << d.votes << " runner-up "
                    << d.runner_up_id << "/" << d.runner_up_votes << " descriptors " << d.descriptors << " flags "
                    << d.flags << "; on board object " << rec->object_id << " votes " << rec->votes << " runner-up "
                    << rec->runner_up_id << "/" << rec->runner_up_votes << " descriptors " << in.count;
    }
  }
  EXPECT_GE(compared, 20u) << json << diagnostics();
  EXPECT_GT(with_descriptors, 0u) << "segments with descriptors went out";
  EXPECT_GT(recognised, 0u) << "some of them recognised (the comparison covers a hit, not only misses)";
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(addressed.size(), 2u) << "both searchers got descriptors (least-loaded)";
  EXPECT_FALSE(addressed.contains(0));
  EXPECT_TRUE(obs_.segments.empty()) << "remote-search sends no segment images";
  EXPECT_EQ(obs_.duplicated(), 0u);
  EXPECT_GT(json_number(json, "offload_results"), 0) << json;
  EXPECT_EQ(json_number(json, "offload_send_failures"), 0) << json;
  std::printf("%zu descriptor samples seen on DDS, %zu compared with on-board search (%zu recognised); %s\n",
              obs_.descriptors.size(), compared, recognised,
              json.substr(json.find("\"offload_workers\"")).substr(0, 200).c_str());
}

TEST_F(RemoteSearch, KilledSearchersFallBackToOnBoardSearchWithoutRestart) { killed_workers_case(36); }

// A board with room for only part of the database: it holds the searchers' file minus an object (`rangesift db
// remove`, which keeps every other object's id), so the searchers' answers and its own fall-back search speak the
// same ids. While searchers answer, the object the board lacks is recognised (by them); once they are gone, the
// board's own search goes on recognising what it holds, and never that object.
TEST_F(RemoteSearch, BoardWithASmallerDatabaseSharesTheSearchersIdsAndFallsBackToWhatItHolds) {
  const std::string full = std::filesystem::path(kDemoConfig).parent_path().string() + "/demo/objects.rsdb";
  const std::string board = dir_ + "/board.rsdb";
  std::filesystem::copy_file(full, board, std::filesystem::copy_options::overwrite_existing);
  ASSERT_EQ(sh(kCli + " db remove --db " + board + " --name graf"), 0);
  auto full_db = db::Database::open(full);
  auto board_db = db::Database::open(board);
  ASSERT_TRUE(full_db && board_db);
  std::int32_t graf = -1;
  for (std::int32_t id = 0; id < 64; ++id) graf = full_db->object_name(id) == "graf" ? id : graf;
  ASSERT_GE(graf, 0);
  ASSERT_EQ(board_db->object_name(graf), "") << "graf removed from the board's copy";
  daemon_env_["RANGESIFT__SEARCH__DATABASE"] = "\"" + board + "\"";
  daemon_env_["RANGESIFT__DDS__ENABLED"] = "true";  // the results topic too: it names what the board lacks

  ASSERT_NO_FATAL_FAILURE(start_daemon(38));
  ASSERT_EQ(cfg_.search.database, board);
  auto detections = dds::DetectionReader::open(participant_, cfg_.dds.topic);
  ASSERT_TRUE(detections) << detections.error().message();
  start_worker(1);
  start_worker(2);
  ASSERT_TRUE(eventually([&] { return stat("offload_workers") == 2; }, 20000)) << diagnostics();
  auto recognised_as = [&](std::int32_t id, const std::set<std::uint64_t>& skip) {
    std::size_t n = 0;
    for (const auto& [sid, ds] : obs_.udp) {
      if (skip.contains(sid)) continue;
      const auto& d = ds.front();
      n += (d.flags & net::kRecognised) != 0 && (id < 0 ? d.object_id != graf : d.object_id == id) ? 1 : 0;
    }
    return n;
  };
  // Until graf has been seen (the demo's posters move; it comes round within seconds).
  const Nanos give_up = monotonic_ns() + 20'000'000'000;
  while (recognised_as(graf, {}) == 0 && monotonic_ns() < give_up) obs_.pump(500);
  EXPECT_GT(recognised_as(graf, {}), 0u) << "the searchers recognise the object the board lacks\n" << diagnostics();
  EXPECT_GT(stat("offload_results"), 0);
  // On the results topic it has the searchers' name for it, though the board's database has none.
  std::vector<dds::Detection> batch;
  std::size_t graf_named = 0, graf_seen = 0;
  for (int i = 0; i < 40 && graf_named == 0; ++i) {
    ASSERT_TRUE(detections->take(batch, 50'000'000));
    for (const auto& d : batch) {
      if (d.result.object_id != graf) continue;
      ++graf_seen;
      graf_named += d.object_name == "graf" ? 1 : 0;
    }
  }
  EXPECT_GT(graf_named, 0u) << graf_seen << " detections of graf's id on the results topic, none named \"graf\"";

  for (auto& w : workers_) w->signal(SIGKILL);
  ASSERT_TRUE(eventually([&] { return stat("offload_workers") == 0; }, 5000)) << diagnostics();
  obs_.pump(1000);  // what the searchers answered before they died is in
  std::set<std::uint64_t> before;
  for (const auto& [sid, ds] : obs_.udp) before.insert(sid);
  const double results0 = stat("results");
  obs_.pump(5000);
  EXPECT_GT(stat("results"), results0 + 10) << "on board after the searchers went";
  EXPECT_EQ(recognised_as(graf, before), 0u) << "the board's own search cannot name what it does not hold";
  EXPECT_GT(recognised_as(-1, before), 0u) << "the board's own search recognises what it holds";
  EXPECT_EQ(obs_.duplicated(), 0u);
  stop_daemon();
}

}  // namespace
}  // namespace rangesift::test
