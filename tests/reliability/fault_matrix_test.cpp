// The fault matrix of issue #11 (the rows that need no Aravis; the RouDi rows are in tests/tap): rangesiftd as a
// subprocess on the synthetic demo, real sockets (unix, UDP on loopback or inside a private network namespace), one
// test per row. Disk full while recording starts its own RouDi (iceoryx builds only).
// The whole binary is one CTest test so the table printed at the end holds every row.
#include <arpa/inet.h>
#include <netinet/in.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <sstream>

#include "net/protocol.hpp"
#if RANGESIFT_WITH_ICEORYX
#include "roudi_fixture.hpp"
#endif
#include "reliability.hpp"

namespace rangesift::test {
namespace {

std::string fmt(const char* f, auto... args) {
  std::string out(std::snprintf(nullptr, 0, f, args...), '\0');
  std::snprintf(out.data(), out.size() + 1, f, args...);
  return out;
}

double seconds(Nanos ns) { return static_cast<double>(ns) / 1e9; }

// Whether the daemon has entered run(): it blocks SIGTERM, SIGINT and SIGHUP only (a library constructor blocks
// every signal for a moment before main(), so SIGUSR1 must not be blocked). Not the handler (SigCgt): the test must
// also catch a daemon that has none.
bool sigterm_blocked(pid_t pid) {
  const std::string st = read_file("/proc/" + std::to_string(pid) + "/status");
  auto mask = [&](const char* field) {
    const auto p = st.find(field);
    return p == std::string::npos ? 0ull : std::strtoull(st.c_str() + p + std::strlen(field), nullptr, 16);
  };
  const unsigned long long bit = 1ull << (SIGTERM - 1);
  const unsigned long long blocked = mask("SigBlk:");
  return (blocked & bit) != 0 && (blocked & (1ull << (SIGUSR1 - 1))) == 0;
}

// (a) The range camera stops delivering for 2 s, then resumes (synthetic stall: only a reopen after it recovers).
TEST(FaultMatrix, RangeCameraStallsTwoSecondsThenResumes) {
  Row row{"range camera stalls 2 s, then resumes",
          "stall reported within the watchdog limit; pings stop, then resume; results resume; same process; drops "
          "counted",
          ""};
  DaemonRun run("stall", 0);
  NotifySocket notify(run.dir + "/notify.sock");
  run.fast_watchdog(notify.path());
  Subprocess d({kDaemon, "--config", kDemoConfig}, run.env, run.dir + "/out", run.dir + "/err");
  ASSERT_TRUE(notify.wait_for("READY=1", 20000)) << run.err();
  ASSERT_TRUE(wait_results(run.socket, 10000)) << run.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const std::string before = status(run.socket);
  const pid_t pid = d.pid();

  const Nanos t_stall = monotonic_ns();
  ASSERT_EQ(status(run.socket, "stall range 2000"), "ok\n");
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  const std::string during = status(run.socket);
  // Generous: the pipeline must come back well after the 2 s stall, even on a loaded machine.
  std::this_thread::sleep_for(std::chrono::milliseconds(2300));
  const double results_after_resume = json_number(status(run.socket), "results");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const std::string after = status(run.socket);

  const auto pings = notify.times("WATCHDOG=1");
  Nanos last_before = 0, first_after = 0, gap = 0;
  for (std::size_t i = 1; i < pings.size(); ++i) {
    if (pings[i] < t_stall) continue;
    if (pings[i] - pings[i - 1] > gap) {
      gap = pings[i] - pings[i - 1];
      last_before = pings[i - 1];
      first_after = pings[i];
    }
  }
  bool status_named = false;
  for (auto& [t, m] : notify.messages())
    status_named |=
        m.starts_with("STATUS=") && m.find("range") != std::string::npos && m.find("stalled") != std::string::npos;
  const std::string err = run.err();
  const bool reopened = err.find("range: recovery step 'reopen' done") != std::string::npos;
  // While range frames are missing, colour frames have nobody to pair with: they are dropped, and counted.
  const double drops_before = stage_number(before, "fusion", "drops") + stage_number(before, "colour", "drops");
  const double drops_during = stage_number(during, "fusion", "drops") + stage_number(during, "colour", "drops");
  const double results_during = json_number(during, "results"), results_end = json_number(after, "results");

  row.observed =
      fmt("pings stopped %.2f s after the stall, resumed after %.2f s; STATUS names it: %s; reopen logged: %s; results "
          "%.0f -> %.0f; colour+fusion drops in the first 1.2 s of the stall: %.0f; pid %d running: %s",
          seconds(last_before - t_stall), seconds(first_after - t_stall), status_named ? "yes" : "no",
          reopened ? "yes" : "no", results_during, results_end, drops_during - drops_before, static_cast<int>(pid),
          d.running() ? "yes" : "no");
  row.check(gap > 1'000'000'000, "WATCHDOG=1 kept coming while the range camera was stalled");
  row.check(last_before - t_stall <= 700'000'000 + 400'000'000, "pings stopped later than limit + one period + slack");
  row.check(first_after - t_stall >= 2'000'000'000, "pings resumed before the camera could recover");
  row.check(first_after > 0 && first_after - t_stall <= 4'500'000'000, "pings did not resume");
  row.check(status_named, "STATUS= should name the stalled range camera");
  row.check(reopened, "the recovery ladder's reopen should be logged");
  row.check(results_end > results_after_resume && results_after_resume > results_during, "results did not resume");
  // ~18 colour frames arrive in those 1.2 s with no range frame to pair with (15 vs 12 fps alone gives ~4).
  row.check(drops_during - drops_before >= 0.4 * 15 * 1.2, "the unpaired colour frames should be counted as drops");
  row.check(d.running(), "the daemon must not exit");
  d.signal(SIGTERM);
  row.check(d.wait(3000) == 0, "exit status 0 after SIGTERM");
  table().push_back(row);
}

// (b) SIFT overloaded: one worker, a noisy range image cut into many small segments (every small fragment is a job).
TEST(FaultMatrix, SiftOverloadedCaptureAndFusionKeepTheirRate) {
  Row row{"SIFT overloaded (1 worker, many segments)",
          "capture/fusion keep their rate; freshest-frame drops counted; latency bounded; RSS flat", ""};
  DaemonRun run("overload", 1);
  std::string text = demo_text();
  text = std::regex_replace(text, std::regex("min_area_px = 20"), "min_area_px = 4");
  text = std::regex_replace(text, std::regex("merge_gap_mm = 150"), "merge_gap_mm = 0");
  text = std::regex_replace(text, std::regex("noise_fraction = 0.005"), "noise_fraction = 0.04");
  text = std::regex_replace(text, std::regex("dropout_fraction = 0.01"), "dropout_fraction = 0.05");
  text = std::regex_replace(text, std::regex("ignore_beyond_mm = 6500"), "ignore_beyond_mm = 8000");
  text = std::regex_replace(text, std::regex("queue_kind = \"lossless\", workers = 2"),
                            "queue_kind = \"lossless\", workers = 1");
  ASSERT_NE(text.find("workers = 1"), std::string::npos);
  const std::string file = run.dir + "/overload.toml";
  write_file(file, text);
  Subprocess d({kDaemon, "--config", file}, run.env, run.dir + "/out", run.dir + "/err");
  ASSERT_TRUE(wait_results(run.socket, 20000)) << run.err();
  std::this_thread::sleep_for(std::chrono::seconds(3));  // warm-up: pools, OpenCV buffers
  const std::string j0 = status(run.socket);
  const ProcSample p0 = sample_proc(d.pid());
  // SIFT's buffers grow in steps while ever larger segments turn up (bounded by the colour image), so "flat" is
  // judged on the second half: no growth trend there.
  std::vector<double> rss;
  for (int i = 0; i < 8; ++i) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    rss.push_back(sample_proc(d.pid()).rss_kib);
  }
  const double rss_max = *std::max_element(rss.begin(), rss.end());
  const double rss_second_half_growth = *std::max_element(rss.begin() + 4, rss.end()) - rss[3];
  const std::string j1 = status(run.socket);
  const ProcSample p1 = sample_proc(d.pid());

  auto rate = [&](const std::string& stage) {
    return (stage_number(j1, stage, "cycles") - stage_number(j0, stage, "cycles")) / 8.0;
  };
  const double colour_fps = rate("colour"), range_fps = rate("range"), fusion_hz = rate("fusion");
  const double segment_fps = rate("segment"), sift_hz = rate("sift-0");
  const double drops = json_number(j1, "segment_drops") - json_number(j0, "segment_drops");
  const double jobs = sift_hz * 8.0 + drops;  // every job the segmenter made went to SIFT or was dropped
  const double latency_p99 = json_number(j1, "latency_p99_ms");
  row.observed =
      fmt("colour %.1f fps (15), range %.1f fps (12), fusion %.1f cycles/s, segment %.1f fps; SIFT %.1f jobs/s of "
          "%.1f offered (%.1fx), %.0f drops counted; latency p99 %.0f ms; RSS %.1f -> max %.1f MiB, last 4 s %+.0f KiB",
          colour_fps, range_fps, fusion_hz, segment_fps, sift_hz, jobs / 8.0, jobs / 8.0 / std::max(sift_hz, 0.1),
          drops, latency_p99, p0.rss_kib / 1024, rss_max / 1024, rss_second_half_growth);
  // Generous: the machine is shared; what matters is that capture does not slow down to SIFT's pace.
  row.check(colour_fps >= 15 * 0.6 && colour_fps <= 15 * 1.2, "colour capture lost its rate");
  row.check(range_fps >= 12 * 0.6 && range_fps <= 12 * 1.2, "range capture lost its rate");
  row.check(fusion_hz >= 0.6 * (colour_fps + range_fps), "fusion stopped taking every frame");
  row.check(segment_fps >= 12 * 0.5, "segmentation slowed to SIFT's pace");
  row.check(jobs / 8.0 >= 3 * sift_hz, "the test did not overload SIFT (offered < 3x handled)");
  row.check(drops > 0, "drops must be counted");
  row.check(latency_p99 > 0 && latency_p99 < 2000, "latency of delivered results unbounded");
  row.check(rss_second_half_growth < 1024, "RSS kept growing under overload (1 MiB or more in the last 4 s)");
  row.check(rss_max - p0.rss_kib < 16 * 1024, "RSS grew by 16 MiB or more under overload");
  row.check(p1.threads == p0.threads && p1.fds == p0.fds, "threads or fds changed");
  d.signal(SIGTERM);
  row.check(d.wait(3000) == 0, "exit status 0 after SIGTERM");
  table().push_back(row);
}

// (c) UDP destination unreachable: unicast to an address no route leads to, inside a private network namespace
// with only lo (down), so every sendto fails with ENETUNREACH.
TEST(FaultMatrix, UdpDestinationUnreachable) {
  Row row{"UDP destination unreachable (ENETUNREACH in a private netns)",
          "sends counted as failed; log rate-limited; pipeline unaffected", ""};
  DaemonRun run("unreach", 2);
  run.env["RANGESIFT__OUTPUT__MODE"] = "\"unicast\"";
  run.env["RANGESIFT__OUTPUT__ADDRESS"] = "\"10.253.1.1\"";
  // unshare execs the daemon in place: the pid is the daemon's. The status socket is a path, reachable from here.
  Subprocess d({"/usr/bin/unshare", "-n", kDaemon, "--config", kDemoConfig}, run.env, run.dir + "/out",
               run.dir + "/err");
  ASSERT_TRUE(wait_results(run.socket, 20000)) << run.err();
  const std::string j0 = status(run.socket);
  const Nanos t0 = monotonic_ns();
  std::this_thread::sleep_for(std::chrono::seconds(5));
  const std::string j1 = status(run.socket);
  const double secs = seconds(monotonic_ns() - t0) + 20;  // + start-up, generously: the log limit is 1 line/s
  const double results = json_number(j1, "results") - json_number(j0, "results");
  const double failures = json_number(j1, "send_failures") - json_number(j0, "send_failures");
  const double colour_fps = stage_number(j1, "colour", "fps");
  d.signal(SIGTERM);
  const int rc = d.wait(3000);
  const std::string err = run.err();
  const std::size_t lines = count_lines(err, "result send failed");
  const bool names_errno = err.find("Network is unreachable") != std::string::npos;
  row.observed = fmt("%.0f results, %.0f send failures in 5 s; %zu log lines (errno named: %s); colour %.1f fps",
                     results, failures, lines, names_errno ? "yes" : "no", colour_fps);
  row.check(results > 10, "results stopped");
  row.check(std::abs(failures - results) <= 2, "every send should have failed and been counted");
  row.check(lines >= 1 && static_cast<double>(lines) <= secs, "the log is not rate-limited (1 line/s)");
  row.check(names_errno, "the log should name the error");
  row.check(colour_fps >= 15 * 0.6, "capture lost its rate");
  row.check(rc == 0, "exit status 0 after SIGTERM");
  table().push_back(row);
}

// One counter of the "Udp:" lines in /proc/PID/net/snmp (the network namespace of that process), -1 if absent.
double udp_snmp(pid_t pid, const std::string& name) {
  const std::string text = read_file("/proc/" + std::to_string(pid) + "/net/snmp");
  const auto names_at = text.find("Udp: ");
  if (names_at == std::string::npos) return -1;
  const auto values_at = text.find("Udp: ", names_at + 5);
  if (values_at == std::string::npos) return -1;
  std::istringstream names(text.substr(names_at + 5, text.find('\n', names_at) - names_at - 5));
  std::istringstream values(text.substr(values_at + 5, text.find('\n', values_at) - values_at - 5));
  std::string n;
  double v = 0;
  while (names >> n && values >> v)
    if (n == name) return v;
  return -1;
}

// (c2) The UDP link cannot keep up: the daemon in a private network namespace sends unicast out of a veth whose
// root qdisc is a token bucket of 1 kbit/s (about one datagram a second) with a long queue. Queued datagrams stay
// charged to the socket, so once its send buffer is full every non-blocking sendto fails with EAGAIN. Then the
// queue is made short: the qdisc drops, which the kernel reports as ENOBUFS only to a socket with IP_RECVERR (the
// daemon does not set it: ICMP errors would then fail unrelated later sends); for UDP it counts them as SndbufErrors
// and the send looks successful. Then the qdisc is removed: sends succeed again.
TEST(FaultMatrix, UdpSendQueueFull) {
  Row row{"UDP send queue full: EAGAIN, ENOBUFS (throttled veth in a private netns)",
          "sends counted as failed; log rate-limited; pipeline unaffected; sends succeed once the link drains "
          "(qdisc drops = ENOBUFS: the kernel hides it from a UDP socket without IP_RECVERR, counted as Udp "
          "SndbufErrors)",
          ""};
  DaemonRun run("enobufs", 8);
  run.env["RANGESIFT__OUTPUT__MODE"] = "\"unicast\"";
  run.env["RANGESIFT__OUTPUT__ADDRESS"] = "\"10.77.0.2\"";
  // A static neighbour entry: no ARP, the datagrams go straight to the qdisc (the peer end drops them: not its MAC).
  const std::string setup =
      "ip link set lo up && ip link add v0 type veth peer name v1 && ip addr add 10.77.0.1/24 dev v0 && "
      "ip link set v0 up && ip link set v1 up && ip neigh add 10.77.0.2 lladdr 02:00:00:00:00:02 dev v0 && "
      "tc qdisc add dev v0 root tbf rate 1kbit burst 1600 limit 10000000 || exit 90; exec \"$0\" --config \"$1\"";
  Subprocess d({"/usr/bin/unshare", "-n", "/bin/sh", "-c", setup, kDaemon, kDemoConfig}, run.env, run.dir + "/out",
               run.dir + "/err");
  const int early = d.wait(300);
  if (early == 90) GTEST_SKIP() << "cannot create a veth with a tbf qdisc here: " << run.err();
  ASSERT_TRUE(wait_results(run.socket, 20000)) << run.err();
  const pid_t pid = d.pid();
  auto tc = [&](const std::string& args) {
    return std::system(("nsenter -t " + std::to_string(pid) + " -n tc " + args + " >/dev/null 2>&1").c_str());
  };
  // 1. The send buffer fills (a few hundred datagrams at about 1/s drained).
  const Nanos fill_by = monotonic_ns() + 60'000'000'000;
  while (json_number(status(run.socket), "send_failures") < 1 && monotonic_ns() < fill_by)
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const std::string j0 = status(run.socket);
  const Nanos t0 = monotonic_ns();
  std::this_thread::sleep_for(std::chrono::seconds(4));
  const std::string j1 = status(run.socket);
  const double full_s = seconds(monotonic_ns() - t0);
  const double full_results = json_number(j1, "results") - json_number(j0, "results");
  const double full_failures = json_number(j1, "send_failures") - json_number(j0, "send_failures");
  const double colour_fps = stage_number(j1, "colour", "fps");
  const std::string err_full = run.err();
  const bool eagain_named = err_full.find("Resource temporarily unavailable") != std::string::npos;
  // 2. A short queue: the qdisc drops (ENOBUFS inside the kernel).
  const int tc_short = tc("qdisc replace dev v0 root tbf rate 1kbit burst 1600 limit 1600");
  std::this_thread::sleep_for(std::chrono::seconds(1));  // the old queue is gone with its qdisc
  const std::string j2 = status(run.socket);
  const double sndbuf0 = udp_snmp(pid, "SndbufErrors");
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const std::string j3 = status(run.socket);
  const double drop_results = json_number(j3, "results") - json_number(j2, "results");
  const double drop_failures = json_number(j3, "send_failures") - json_number(j2, "send_failures");
  const double sndbuf_errors = udp_snmp(pid, "SndbufErrors") - sndbuf0;
  // 3. No qdisc: the link drains at once.
  const int tc_del = tc("qdisc del dev v0 root");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const std::string j4 = status(run.socket);
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const std::string j5 = status(run.socket);
  const double free_results = json_number(j5, "results") - json_number(j4, "results");
  const double free_failures = json_number(j5, "send_failures") - json_number(j4, "send_failures");
  const bool alive = d.running();
  d.signal(SIGTERM);
  const int rc = d.wait(3000);
  const std::string err = run.err();
  const std::size_t lines = count_lines(err, "result send failed");
  const double log_window_s = seconds(monotonic_ns() - t0) + 60;  // generously: the limit is 1 line/s
  row.observed =
      fmt("queue full: %.0f of %.0f sends failed in %.1f s (EAGAIN named: %s), colour %.1f fps; short queue: %.0f "
          "results, %.0f failures seen, %.0f kernel SndbufErrors (ENOBUFS); no qdisc: %.0f results, %.0f failures; "
          "%zu log lines in all",
          full_failures, full_results, full_s, eagain_named ? "yes" : "no", colour_fps, drop_results, drop_failures,
          sndbuf_errors, free_results, free_failures, lines);
  row.check(full_results > 5, "results stopped while the send queue was full");
  // About one datagram a second still drains; every other send fails and is counted.
  row.check(full_failures >= full_results - 2 * full_s - 2 && full_failures <= full_results,
            "sends into a full send buffer should fail and be counted");
  row.check(eagain_named, "the log should name the error (EAGAIN)\n" + err_full);
  row.check(colour_fps >= 15 * 0.6, "capture lost its rate");
  row.check(tc_short == 0 && tc_del == 0, "tc in the daemon's network namespace failed");
  row.check(drop_results > 5 && sndbuf_errors > 0, "the short queue should drop (kernel SndbufErrors)");
  row.check(free_results > 5 && free_failures == 0, "sends should succeed again once the link drains");
  row.check(lines >= 1 && static_cast<double>(lines) <= log_window_s, "the log is not rate-limited (1 line/s)");
  row.check(alive && rc == 0, "the daemon should keep running and exit 0 after SIGTERM");
  table().push_back(row);
}

// (d) SIGTERM during start-up (at several points before READY=1) and during a camera reopen.
TEST(FaultMatrix, SigtermDuringStartupAndDuringReopen) {
  Row row{"SIGTERM during start-up / during a camera reopen", "exit status 0 within 1.5 s", ""};
  std::string observed;
  // Delays count from the moment the daemon took SIGTERM over (its first act in run()): before that, in the dynamic
  // loader and library constructors, the default action ends it, which systemd also counts as a clean stop.
  for (int delay_ms : {0, 50, 200, 500}) {
    DaemonRun run("term" + std::to_string(delay_ms), 3);
    NotifySocket notify(run.dir + "/notify.sock");
    run.env["NOTIFY_SOCKET"] = notify.path();
    Subprocess d({kDaemon, "--config", kDemoConfig}, run.env, run.dir + "/out", run.dir + "/err");
    const Nanos blocked_by = monotonic_ns() + 10'000'000'000;
    while (!sigterm_blocked(d.pid()) && monotonic_ns() < blocked_by)
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    const bool ready = !notify.times("READY=1").empty();
    const Nanos t = monotonic_ns();
    d.signal(SIGTERM);
    const int rc = d.wait(5000);
    const double took = seconds(monotonic_ns() - t);
    observed += fmt("%s+%d ms%s: rc %d in %.2f s", observed.empty() ? "" : "; ", delay_ms,
                    ready ? " (after READY)" : " (before READY)", rc, took);
    row.check(rc == 0, fmt("SIGTERM %d ms after spawn: exit status %d (-2: killed by a signal)", delay_ms, rc) + "\n" +
                           run.err());
    row.check(took <= 1.5, fmt("SIGTERM %d ms after spawn: took %.2f s", delay_ms, took));
  }
  {
    DaemonRun run("termreopen", 3);
    run.env["RANGESIFT__WATCHDOG__STALL_MS"] = "200";
    run.env["RANGESIFT__WATCHDOG__RECOVER_INTERVAL_MS"] = "100";
    Subprocess d({kDaemon, "--config", kDemoConfig}, run.env, run.dir + "/out", run.dir + "/err");
    ASSERT_TRUE(wait_results(run.socket, 20000)) << run.err();
    ASSERT_EQ(status(run.socket, "stall colour 5000"), "ok\n");
    // Wait until the ladder has tried (and failed) a reopen: the capture thread is inside recovery.
    const Nanos end = monotonic_ns() + 5'000'000'000;
    while (run.err().find("colour: recovery step 'reopen' failed") == std::string::npos && monotonic_ns() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const bool in_ladder = run.err().find("colour: recovery step 'reopen' failed") != std::string::npos;
    const Nanos t = monotonic_ns();
    d.signal(SIGTERM);
    const int rc = d.wait(5000);
    const double took = seconds(monotonic_ns() - t);
    observed += fmt("; during reopen attempts (seen: %s): rc %d in %.2f s", in_ladder ? "yes" : "no", rc, took);
    row.check(in_ladder, "the recovery ladder did not reach 'reopen'");
    row.check(rc == 0, "SIGTERM during a camera reopen: exit status 0\n" + run.err());
    row.check(took <= 1.5, "SIGTERM during a camera reopen: took longer than 1.5 s");
  }
  row.observed = observed;
  table().push_back(row);
}

// (e) Bad config files and databases: the daemon exits non-zero with a message naming the file; never a crash.
TEST(FaultMatrix, BadConfigAndBadDatabase) {
  Row row{"bad config / bad database", "clear message naming what and where; exit non-zero; never a crash", ""};
  const std::string dir = temp_dir("badinput");
  const std::string real_db = std::filesystem::path(kDemoConfig).parent_path().string() + "/demo/objects.rsdb";
  const std::string db_bytes = read_file(real_db);
  ASSERT_GT(db_bytes.size(), 1000u);
  std::mt19937 rng(11);
  std::string garbage(4096, '\0');
  for (auto& c : garbage) c = static_cast<char>(rng());
  std::string flipped = db_bytes;  // the header intact, the payload damaged
  for (std::size_t i = flipped.size() / 2; i < flipped.size() / 2 + 64; ++i)
    flipped[i] = static_cast<char>(~flipped[i]);

  struct Case {
    std::string name, config_text, db_text;  // empty db_text: keep the demo database
    bool config_is_dir = false, missing_config = false;
  };
  const std::vector<Case> cases = {
      {"missing config file", "", "", false, true},
      {"config is a directory", "", "", true, false},
      {"config is binary garbage", garbage, ""},
      {"config is empty", "", ""},
      {"config truncated mid-table", demo_text().substr(0, demo_text().find("[[camera]]") + 30), ""},
      {"database is garbage", demo_text(), garbage},
      {"database is empty", demo_text(), std::string(" ", 0)},
      {"database truncated", demo_text(), db_bytes.substr(0, db_bytes.size() / 3)},
      {"database payload damaged", demo_text(), flipped},
      {"database missing", demo_text(), "<missing>"},
  };
  std::string observed;
  int i = 0;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string base = dir + "/case" + std::to_string(i++);
    std::string file = base + ".toml";
    std::string named = file;  // what the message must name
    if (c.config_is_dir) {
      std::filesystem::create_directories(file);
    } else if (!c.missing_config) {
      std::string text = c.config_text;
      if (!c.db_text.empty() || c.name == "database is empty") {
        const std::string db = base + ".rsdb";
        if (c.db_text != "<missing>") write_file(db, c.db_text);
        text = std::regex_replace(text, std::regex("database = \"[^\"]*\""), "database = \"" + db + "\"");
        named = db;
      }
      write_file(file, text);
    }
    std::map<std::string, std::string> env{{"RANGESIFT__DAEMON__STATUS_SOCKET", "\"" + dir + "/s.sock\""},
                                           {"RANGESIFT__OUTPUT__PORT", std::to_string(unique_port(4))}};
    Subprocess d({kDaemon, "--config", file}, env, base + ".out", base + ".err");
    const int rc = d.wait(20000);
    const std::string err = read_file(base + ".err");
    const bool names = err.find(named) != std::string::npos;
    const auto first_line = err.substr(0, err.find('\n', err.find(named) == std::string::npos ? 0 : err.find(named)));
    observed +=
        fmt("%s%s: rc %d%s", observed.empty() ? "" : "; ", c.name.c_str(), rc, names ? "" : " (path NOT named)");
    row.check(rc > 0, c.name + ": exit status " + std::to_string(rc) + " (-1: still running, -2: crashed)\n" + err);
    row.check(names, c.name + ": the message should name " + named + ":\n" + err);
    if (rc == -1) d.signal(SIGKILL);
    std::printf("[ bad input ] %s -> rc %d: %s\n", c.name.c_str(), rc,
                err.substr(0, std::min<std::size_t>(err.size(), 300)).c_str());
  }
  row.observed = observed;
  table().push_back(row);
}

// (e) Garbage datagrams to `rangesift listen`: each one is reported, none ends or crashes it; a valid one after them
// is still printed.
TEST(FaultMatrix, GarbageDatagramsToListen) {
  Row row{"garbage UDP datagrams to `rangesift listen`",
          "each reported with what is wrong; never a crash; the next valid datagram printed", ""};
  DaemonRun run("listen", 5);
  const int port = unique_port(5);
  const std::string cfg = run.dir + "/listen.toml";
  write_file(cfg, std::regex_replace(demo_text(), std::regex("port = 47800"), "port = " + std::to_string(port)));
  Subprocess listen({kCli, "listen", "--config", cfg, "--json", "--count", "1", "--seconds", "30"}, {},
                    run.dir + "/out", run.dir + "/err");
  // listen loads the database before it binds; give it time, then send until the valid datagram is printed.
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  auto send = [&](const std::string& bytes) {
    ::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  };
  std::array<std::uint8_t, net::kDatagramBytes> valid_bytes{};
  net::ResultDatagram valid;
  valid.sequence = 4242;
  valid.object_id = 1;
  valid.votes = 9;
  net::encode(valid, valid_bytes);
  const std::string good(valid_bytes.begin(), valid_bytes.end());
  std::string wrong_version = good, short_length = good.substr(0, 40), huge(4000, 'x');
  wrong_version[4] = 99;
  wrong_version[5] = 99;
  std::mt19937 rng(3);
  std::string random(96, '\0');
  for (auto& c : random) c = static_cast<char>(rng());
  const std::vector<std::pair<std::string, std::string>> garbage = {
      {"3 bytes", "abc"},          {"random 96 bytes", random}, {"RSFT, version 99", wrong_version},
      {"truncated", short_length}, {"4000 bytes of x", huge},   {"empty", ""}};
  // listen binds only after loading the database: garbage until it reports some (so it is bound), one more round of
  // every kind, then the valid datagram until it prints it and exits (--count 1).
  const Nanos end = monotonic_ns() + 25'000'000'000;
  while (listen.running() && monotonic_ns() < end &&
         read_file(run.dir + "/err").find("datagram from") == std::string::npos) {
    for (auto& [name, bytes] : garbage) send(bytes);
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  }
  for (auto& [name, bytes] : garbage) send(bytes);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  while (listen.running() && monotonic_ns() < end) {
    send(good);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ::close(fd);
  const int rc = listen.wait(2000);
  const std::string out = read_file(run.dir + "/out"), err = read_file(run.dir + "/err");
  const bool printed = out.find("\"seq\":4242") != std::string::npos;
  const bool msg_short = err.find("shorter than") != std::string::npos;
  const bool msg_magic = err.find("bad magic") != std::string::npos;
  const bool msg_version = err.find("protocol version") != std::string::npos;
  const bool msg_length = err.find("length") != std::string::npos;
  const bool msg_where = err.find("datagram from 127.0.0.1:") != std::string::npos;
  row.observed =
      fmt("rc %d; valid datagram printed: %s; messages: short %s, magic %s, version %s, length %s, sender named %s", rc,
          printed ? "yes" : "no", msg_short ? "yes" : "no", msg_magic ? "yes" : "no", msg_version ? "yes" : "no",
          msg_length ? "yes" : "no", msg_where ? "yes" : "no");
  row.check(rc == 0, "listen exit status " + std::to_string(rc) + "\n" + err);
  row.check(printed, "the valid datagram after the garbage was not printed");
  row.check(msg_short && msg_magic && msg_version && msg_length && msg_where,
            "each kind of garbage should be named:\n" + err);
  std::printf("[ listen stderr ] %s\n", err.substr(0, std::min<std::size_t>(err.size(), 600)).c_str());
  table().push_back(row);
}

// (f) Disk full while writing a database: `rangesift db build` into a tiny tmpfs mounted in a private mount
// namespace; the previous database at that path must stay intact (write to a temporary, fsync, rename).
TEST(FaultMatrix, DiskFullWhileWritingADatabase) {
  Row row{"disk full while writing a database (tmpfs in a private mount ns)",
          "clear error naming the file; exit non-zero; the previous database intact", ""};
  const std::string dir = temp_dir("diskfull");
  const std::string demo_dir = std::filesystem::path(kDemoConfig).parent_path().string() + "/demo";
  const std::string old_db = demo_dir + "/objects-1oct.rsdb";  // the smaller of the two demo databases
  const auto old_size = std::filesystem::file_size(old_db);
  const auto new_size = std::filesystem::file_size(demo_dir + "/objects.rsdb");
  ASSERT_LT(old_size + 8192, new_size) << "the test needs an old database smaller than the new one";
  // Room for the old file and a bit, not for the new one next to it.
  const auto room_kib = (old_size + (new_size - old_size) / 2) / 1024 + 8;
  const std::string mnt = dir + "/mnt";
  std::filesystem::create_directories(mnt);
  const std::string script =
      fmt("set -u; mount -t tmpfs -o size=%lluk tmpfs '%s' || exit 90; cp '%s' '%s/objects.rsdb' || exit 91; "
          "'%s' db build --manifest '%s/objects.toml' --out '%s/objects.rsdb'; rc=$?; echo rc=$rc; "
          "cmp '%s' '%s/objects.rsdb' && echo intact; ls -a '%s' | grep -c tmp || true",
          static_cast<unsigned long long>(room_kib), mnt.c_str(), old_db.c_str(), mnt.c_str(), kCli.c_str(),
          demo_dir.c_str(), mnt.c_str(), old_db.c_str(), mnt.c_str(), mnt.c_str());
  Subprocess sh({"/usr/bin/unshare", "-m", "/bin/sh", "-c", script}, {}, dir + "/out", dir + "/err");
  const int rc = sh.wait(60000);
  const std::string out = read_file(dir + "/out"), err = read_file(dir + "/err");
  if (rc == 90) GTEST_SKIP() << "cannot mount a tmpfs here: " << err;
  const bool failed = out.find("rc=0") == std::string::npos && out.find("rc=") != std::string::npos;
  const bool intact = out.find("intact") != std::string::npos;
  const bool enospc = err.find("No space left on device") != std::string::npos;
  const bool names = err.find(mnt + "/objects.rsdb") != std::string::npos;
  const bool no_leftover = out.find("\n0\n") != std::string::npos;
  row.observed = fmt("db build %s; ENOSPC named: %s; path named: %s; previous file intact: %s; temporaries left: %s",
                     failed ? "failed" : "SUCCEEDED", enospc ? "yes" : "no", names ? "yes" : "no",
                     intact ? "yes" : "no", no_leftover ? "none" : "some");
  row.check(failed, "db build should fail on a full disk\n" + out + err);
  row.check(enospc && names, "the error should name ENOSPC and the file\n" + err);
  row.check(intact, "the previous database must stay intact\n" + out);
  row.check(no_leftover, "a temporary file was left behind\n" + out);
  std::printf("[ disk full ] %s", err.c_str());
  table().push_back(row);
}

#if RANGESIFT_WITH_ICEORYX
// (f) Disk full while recording: `rangesift record` (the daemon's fused tap, through a RouDi this test starts) into a
// 6 MiB tmpfs mounted in a private mount namespace: about six colour/range pairs of the demo fit. The recorder must
// stop with an error naming the file and ENOSPC, the daemon must not notice, and the recording must read (with the
// project's reader, `rangesift play --info`) up to its last complete record.
TEST(FaultMatrix, DiskFullWhileRecording) {
  Row row{"disk full while recording (`rangesift record` into a tmpfs in a private mount ns)",
          "clear error naming the file; the daemon keeps running; the recording readable up to its last complete "
          "record",
          ""};
  if (tap::roudi_present()) GTEST_SKIP() << "a RouDi is already running on this host; this test starts its own";
  auto roudi = tap::testing::start_roudi(RANGESIFT_SOURCE_DIR "/tests/tap/roudi_daemon_test.toml");
  ASSERT_TRUE(tap::roudi_present()) << "iox-roudi did not start";
  DaemonRun run("recfull", 9);
  const std::string instance = "recfull-" + std::to_string(::getpid());
  run.env["RANGESIFT_ROUDI_CONFIG"] = RANGESIFT_SOURCE_DIR "/tests/tap/roudi_daemon_test.toml";
  run.env["RANGESIFT_TAP_INSTANCE"] = instance;
  Subprocess d({kDaemon, "--config", kDemoConfig}, run.env, run.dir + "/out", run.dir + "/err");
  ASSERT_TRUE(wait_results(run.socket, 20000)) << run.err();
  const std::string mnt = run.dir + "/mnt", rec = mnt + "/full.rsrec";
  std::filesystem::create_directories(mnt);
  const std::string script =
      fmt("set -u; mount -t tmpfs -o size=6144k tmpfs '%s' || exit 90; '%s' record --instance '%s' --out '%s' "
          "--duration 60; echo rc=$?; df -k '%s' | tail -1; '%s' play --info '%s'; echo info_rc=$?",
          mnt.c_str(), kCli.c_str(), instance.c_str(), rec.c_str(), mnt.c_str(), kCli.c_str(), rec.c_str());
  Subprocess sh({"/usr/bin/unshare", "-m", "/bin/sh", "-c", script}, {}, run.dir + "/rec.out", run.dir + "/rec.err");
  const int sh_rc = sh.wait(90000);
  const std::string out = read_file(run.dir + "/rec.out"), err = read_file(run.dir + "/rec.err");
  if (sh_rc == 90) GTEST_SKIP() << "cannot mount a tmpfs here: " << err;
  // The daemon after the recorder's failure: still running, still producing results.
  const double results_then = json_number(status(run.socket), "results");
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const double results_later = json_number(status(run.socket), "results");
  const bool alive = d.running();
  d.signal(SIGTERM);
  const int rc = d.wait(5000);

  std::smatch m;
  const int record_rc = std::regex_search(out, m, std::regex("rc=(\\d+)")) ? std::stoi(m[1].str()) : -1;
  const int info_rc = std::regex_search(out, m, std::regex("info_rc=(\\d+)")) ? std::stoi(m[1].str()) : -1;
  const long records = std::regex_search(out, m, std::regex("records: (\\d+)")) ? std::stol(m[1].str()) : -1;
  const std::string info_status =
      std::regex_search(out, m, std::regex("status: ([a-z]+)")) ? m[1].str() : std::string("?");
  const bool enospc = err.find("No space left on device") != std::string::npos;
  const bool names = err.find("rangesift record: write(" + rec + ")") != std::string::npos ||
                     err.find("rangesift record: writev(" + rec + ")") != std::string::npos;
  row.observed =
      fmt("record rc %d, ENOSPC named: %s, file named: %s; play --info: %ld complete records, status %s (rc %d); "
          "daemon running: %s, results %.0f -> %.0f in 2 s after, exit %d",
          record_rc, enospc ? "yes" : "no", names ? "yes" : "no", records, info_status.c_str(), info_rc,
          alive ? "yes" : "no", results_then, results_later, rc);
  row.check(record_rc != 0 && record_rc != -1, "rangesift record should fail on a full disk\n" + out + err);
  row.check(enospc && names, "the error should name ENOSPC and the file\n" + err);
  // 6 MiB: the first 4 MiB flush (4 pairs) fits; records are written whole in order, so every complete one reads.
  row.check(records >= 8, "the recording should read up to its last complete record\n" + out);
  row.check(info_status == "truncated" || info_status == "unclosed", "the reader should see a cut, not damage\n" + out);
  row.check(info_rc == 3, "play --info: exit 3 (cut short) expected\n" + out);
  row.check(alive && results_later > results_then, "the daemon should keep running and producing results");
  row.check(rc == 0, "daemon exit status 0 after SIGTERM");
  std::printf("[ disk full while recording ] %s%s", out.c_str(), err.c_str());
  table().push_back(row);
}
#endif

[[maybe_unused]] auto* const printer = ::testing::AddGlobalTestEnvironment(new TablePrinter);

}  // namespace
}  // namespace rangesift::test
