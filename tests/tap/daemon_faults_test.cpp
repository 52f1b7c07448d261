// Issue #11 fault rows for the taps, against rangesiftd as a subprocess (synthetic demo source), with a RouDi this
// test starts and kills itself (its own config, tests/tap/roudi_daemon_test.toml):
//   RouDi absent at start, killed mid-run, restarted    -> pipeline unaffected; taps re-attach
//   tap consumer SIGKILLed while holding samples        -> pipeline unaffected; the pool returns to its baseline
// Each prints one row of the fault table. Every wait is bounded.
#include <gtest/gtest.h>

#include <cstdio>
#include <regex>

#include "../functional/subprocess.hpp"
#include "daemon/status_server.hpp"
#include "roudi_fixture.hpp"

namespace rangesift::tap {
namespace {

using testing::Child;
using testing::eventually;
using testing::start_roudi;

const std::string kDaemon = RANGESIFTD_PATH;
const std::string kDemoConfig = RANGESIFT_DEMO_CONFIG_PATH;
const std::string kConsumer = TAP_CONSUMER_PATH;
const std::string kRoudiConfig = RANGESIFT_SOURCE_DIR "/tests/tap/roudi_daemon_test.toml";

struct Daemon {
  std::string dir, socket, instance;
  std::unique_ptr<rangesift::test::Subprocess> proc;
  explicit Daemon(const std::string& name) : dir(rangesift::test::temp_dir(name)), socket(dir + "/status.sock") {
    instance = "faults-" + std::to_string(::getpid());
    std::map<std::string, std::string> env;
    env["RANGESIFT__DAEMON__STATUS_SOCKET"] = "\"" + socket + "\"";
    env["RANGESIFT__OUTPUT__PORT"] = std::to_string(21000 + ::getpid() % 4000);
    env["RANGESIFT_LOG"] = "info";
    env["RANGESIFT_ROUDI_CONFIG"] = kRoudiConfig;
    env["RANGESIFT_TAP_INSTANCE"] = instance;
    proc = std::make_unique<rangesift::test::Subprocess>(std::vector<std::string>{kDaemon, "--config", kDemoConfig},
                                                         env, dir + "/out", dir + "/err");
  }
  [[nodiscard]] std::string json() const {
    auto r = daemon::status_request(socket, "json", 2000);
    return r ? *r : std::string();
  }
  [[nodiscard]] double results() const {
    const auto j = json();
    const auto pos = j.find("\"results\":");
    return pos == std::string::npos ? -1 : std::atof(j.c_str() + pos + 10);
  }
  // Frames the capture stage could not take for lack of a pool buffer ("drops" of the camera's stage).
  [[nodiscard]] long capture_drops(const std::string& camera) const {
    std::smatch m;
    const auto j = json();
    if (!std::regex_search(j, m, std::regex("\\{\"name\":\"" + camera + "\"[^}]*\"drops\":(\\d+)"))) return -1;
    return std::atol(m[1].str().c_str());
  }
  // Waits until results rise above `above`.
  bool results_rise(double above, Nanos timeout_ns = 15'000'000'000) const {
    return eventually([&] { return results() > above; }, timeout_ns);
  }
  [[nodiscard]] std::string err() const { return rangesift::test::read_file(dir + "/err"); }
};

// A consumer of the daemon's fused tap: true once it printed a sample (bounded by its own --timeout).
bool consumer_gets_samples(const std::string& instance) {
  Child c({kConsumer, "--instance", instance, "--count", "2", "--timeout", "30"}, true);
  return !c.line_starting("fused").empty();
}

// Used chunks of RouDi's 2 MiB pool (the fused samples), from one introspection snapshot; -1 if none came.
long fused_pool_used() {
  Child c({kConsumer, "--mempool", "2", "--timeout", "10"}, true);
  long used = -1;
  // The first snapshot can predate our question; take the last complete one.
  for (std::string l = c.line(); !l.empty(); l = c.line()) {
    unsigned seg = 0, chunk = 0, n_used = 0, total = 0;
    if (std::sscanf(l.c_str(), "mempool %u %u %u %u", &seg, &chunk, &n_used, &total) == 4 && chunk >= 2'000'000 &&
        total == 8) {
      used = n_used;
    }
  }
  return used;
}

void skip_if_roudi_running() {
  if (roudi_present()) GTEST_SKIP() << "a RouDi is already running on this host; these tests start their own";
}

TEST(DaemonTapFaults, RoudiAbsentAtStartKilledMidRunRestarted) {
  skip_if_roudi_running();
  if (::testing::Test::IsSkipped()) return;
  Daemon d("tapfault-roudi");
  ASSERT_TRUE(d.results_rise(0, 30'000'000'000)) << d.err();
  const double r0 = d.results();
  ASSERT_TRUE(d.results_rise(r0)) << "pipeline stalled without RouDi";
  EXPECT_NE(d.err().find("RouDi not running"), std::string::npos) << d.err();

  auto roudi = start_roudi(kRoudiConfig);
  ASSERT_TRUE(roudi_present());
  const Nanos t_up = monotonic_ns();
  ASSERT_TRUE(consumer_gets_samples(d.instance)) << "taps did not attach when RouDi started\n" << d.err();
  const double attach_s = static_cast<double>(monotonic_ns() - t_up) / 1e9;

  roudi.kill_now(SIGKILL);
  const double r1 = d.results();
  ASSERT_TRUE(d.results_rise(r1 + 5)) << "pipeline stalled after RouDi was killed";
  ASSERT_TRUE(eventually([&] { return d.err().find("RouDi went away") != std::string::npos; }))
      << "the daemon did not notice RouDi's death\n"
      << d.err();

  roudi = start_roudi(kRoudiConfig);
  const Nanos t_again = monotonic_ns();
  ASSERT_TRUE(consumer_gets_samples(d.instance)) << "taps did not re-attach after RouDi's restart\n" << d.err();
  const double reattach_s = static_cast<double>(monotonic_ns() - t_again) / 1e9;
  const double r2 = d.results();
  ASSERT_TRUE(d.results_rise(r2)) << "pipeline stalled after RouDi's restart";
  EXPECT_TRUE(d.proc->running()) << "the daemon was restarted or died";
  std::printf(
      "| RouDi absent at start, killed mid-run, restarted | results %.0f -> %.0f -> %.0f -> %.0f, same daemon; "
      "taps attached %.1f s after start, re-attached %.1f s after restart | PASS |\n",
      r0, r1, r2, d.results(), attach_s, reattach_s);
  roudi.kill_now(SIGKILL);
}

TEST(DaemonTapFaults, ConsumerSigkilledWhileHoldingSamples) {
  skip_if_roudi_running();
  if (::testing::Test::IsSkipped()) return;
  auto roudi = start_roudi(kRoudiConfig);
  Daemon d("tapfault-consumer");
  ASSERT_TRUE(d.results_rise(0, 30'000'000'000)) << d.err();
  ASSERT_TRUE(eventually([&] { return d.err().find("attached to RouDi") != std::string::npos; }, 20'000'000'000))
      << d.err();
  // Baseline after a first consumer: the publisher keeps its last chunk for reuse (iceoryx ChunkSender).
  ASSERT_TRUE(consumer_gets_samples(d.instance)) << d.err();
  // Settled: the first consumer's chunks go back when RouDi has processed its exit.
  long baseline = fused_pool_used();
  for (int i = 0; i < 10; ++i) {
    const long again = fused_pool_used();
    if (again == baseline) break;
    baseline = again;
  }
  ASSERT_GE(baseline, 0) << "no mempool introspection from RouDi";
  const long drops_before = d.capture_drops("colour");

  Child holder({kConsumer, "--instance", d.instance, "--hold", "2", "--timeout", "30"}, true);
  ASSERT_EQ(holder.line_starting("holding"), "holding 2");
  const long held = fused_pool_used();
  EXPECT_GE(held, baseline + 2) << "the consumer's samples should occupy fused chunks";
  const double r0 = d.results();
  holder.kill_now(SIGKILL);
  const Nanos t_kill = monotonic_ns();
  ASSERT_TRUE(d.results_rise(r0 + 5)) << "pipeline disturbed by the consumer's death";
  // RouDi notices the dead process (keep-alive, ~1.5 s) and takes its chunks back.
  long after = -1;
  ASSERT_TRUE(eventually(
      [&] {
        after = fused_pool_used();
        return after >= 0 && after <= baseline;
      },
      30'000'000'000))
      << "fused pool used chunks " << after << ", baseline " << baseline;
  const double back_s = static_cast<double>(monotonic_ns() - t_kill) / 1e9;
  EXPECT_TRUE(consumer_gets_samples(d.instance)) << "a new consumer gets nothing";
  const long drops_after = d.capture_drops("colour");
  EXPECT_EQ(drops_after, drops_before) << "capture ran out of pool buffers";
  EXPECT_TRUE(d.proc->running());
  std::printf(
      "| tap consumer SIGKILLed while holding samples | results %.0f -> %.0f; fused mempool used chunks %ld "
      "(baseline) -> %ld (held) -> %ld within %.1f s; colour pool-exhausted drops %ld -> %ld | PASS |\n",
      r0, d.results(), baseline, held, after, back_s, drops_before, drops_after);
}

}  // namespace
}  // namespace rangesift::tap
