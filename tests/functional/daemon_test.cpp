// rangesiftd as a subprocess, with real sockets: sd_notify protocol over a NOTIFY_SOCKET the test owns, watchdog
// behaviour under a stalled source, signals, configuration errors, the UDP results decoded by an independent
// Python client, and recognition accuracy on the synthetic demo against the generator's ground truth.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <set>

#include "daemon_harness.hpp"

namespace rangesift::test {
namespace {

const std::string kDecoder = RANGESIFT_DECODER_PATH;

TEST(Daemon, NotifyReadyWatchdogStallRecoveryAndSigterm) {
  DaemonRun run("notify", 0);
  NotifySocket notify(run.dir + "/notify.sock");
  run.fast_watchdog(notify.path());
  Subprocess d({kDaemon, "--config", kDemoConfig}, run.env, run.dir + "/out", run.dir + "/err");
  ASSERT_TRUE(notify.wait_for("READY=1", 15000)) << read_file(run.dir + "/err");
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  EXPECT_GE(notify.times("WATCHDOG=1").size(), 3u) << "periodic WATCHDOG=1 expected while every stage is fresh";
  // READY only after every stage ran: the status socket must already show results flowing soon after.
  ASSERT_TRUE(wait_results(run.socket, 5000));

  // Stall the colour camera for 2.5 s: it can only be reopened after that. Pings must stop within the limit
  // (0.7 s + one period) and resume after the recovery.
  const Nanos t_stall = monotonic_ns();
  ASSERT_EQ(status(run.socket, "stall colour 2500"), "ok\n");
  std::this_thread::sleep_for(std::chrono::milliseconds(4500));
  const auto pings = notify.times("WATCHDOG=1");
  Nanos last_before_gap = 0, first_after_gap = 0, longest_gap = 0;
  for (std::size_t i = 1; i < pings.size(); ++i) {
    if (pings[i] < t_stall) continue;
    const Nanos gap = pings[i] - pings[i - 1];
    if (gap > longest_gap) {
      longest_gap = gap;
      last_before_gap = pings[i - 1];
      first_after_gap = pings[i];
    }
  }
  ASSERT_GT(longest_gap, 1'000'000'000) << "WATCHDOG=1 kept coming while the colour camera was stalled";
  EXPECT_LE(last_before_gap - t_stall, 700'000'000 + 300'000'000) << "pings stopped later than the limit";
  EXPECT_GE(first_after_gap - t_stall, 2'500'000'000) << "pings resumed before the camera could recover";
  bool status_named_stall = false;
  for (auto& [t, m] : notify.messages())
    status_named_stall |=
        m.starts_with("STATUS=") && m.find("colour") != std::string::npos && m.find("stalled") != std::string::npos;
  EXPECT_TRUE(status_named_stall) << "STATUS= should name the stalled stage";
  const std::string err = read_file(run.dir + "/err");
  EXPECT_NE(err.find("recovery step 'reopen' done"), std::string::npos) << err;

  // SIGTERM: STOPPING=1, exit status 0 within 1 s.
  const Nanos t_term = monotonic_ns();
  d.signal(SIGTERM);
  const int rc = d.wait(1000);
  const Nanos took = monotonic_ns() - t_term;
  EXPECT_EQ(rc, 0) << "exit status (or -1: still running after 1 s)";
  EXPECT_LE(took, 1'000'000'000);
  EXPECT_TRUE(notify.wait_for("STOPPING=1", 200));
}

TEST(Daemon, SighupReloadsRuntimeParamsAndRejectsABadFile) {
  DaemonRun run("sighup", 1);
  // Pinning to CPUs this machine does not have is refused: one warning, and the daemon runs without it.
  run.env["RANGESIFT__THREADS__SIFT__CPU"] = "[1000, 1001]";
  run.env["RANGESIFT__THREADS__SEGMENT__CPU"] = "1002";
  const std::string file = run.dir + "/rangesift.toml";
  write_file(file, demo_text());
  Subprocess d({kDaemon, "--config", file}, run.env, run.dir + "/out", run.dir + "/err");
  ASSERT_TRUE(wait_results(run.socket, 15000)) << read_file(run.dir + "/err");

  // A good change: bins 9 -> 12 and min votes 3 -> 4, without a restart.
  std::string text = demo_text();
  text = std::regex_replace(text, std::regex("bins = 9"), "bins = 12");
  text = std::regex_replace(text, std::regex("min_votes = 3"), "min_votes = 4");
  write_file(file, text);
  d.signal(SIGHUP);
  // Applied by the main thread, which may still be finishing start-up (results flow before READY): a SIGHUP then
  // waits, pending, until it is done.
  std::string j = status(run.socket);
  for (int i = 0; i < 250 && json_number(j, "generation") < 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    j = status(run.socket);
  }
  EXPECT_EQ(json_number(j, "bins"), 12) << j;
  EXPECT_EQ(json_number(j, "min_votes"), 4) << j;

  // A bad file: rejected with a message naming the key; the daemon keeps running on the previous parameters.
  write_file(file, std::regex_replace(text, std::regex("bins = 12"), "bins = 0"));
  d.signal(SIGHUP);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  EXPECT_TRUE(d.running());
  j = status(run.socket);
  EXPECT_EQ(json_number(j, "bins"), 12) << j;
  const double results_before = json_number(j, "results");
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  EXPECT_GT(json_number(status(run.socket), "results"), results_before) << "still producing results";
  const std::string err = read_file(run.dir + "/err");
  EXPECT_NE(err.find("SIGHUP: new configuration rejected"), std::string::npos) << err;
  EXPECT_NE(err.find("segment.bins: 0: out of range (allowed 1..256)"), std::string::npos) << err;
  std::size_t warnings = 0;
  for (auto pos = err.find("real-time set-up refused"); pos != std::string::npos;
       pos = err.find("real-time set-up refused", pos + 1)) {
    ++warnings;
  }
  EXPECT_EQ(warnings, 1u) << err;
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(2000), 0);
}

struct BadCase {
  const char* name;
  const char* from;  // regex in the demo config
  const char* to;
  const char* message;  // expected in stderr
};

TEST(Daemon, BadConfigFilesAreRejectedWithTheirMessage) {
  const BadCase cases[] = {
      {"unknown_key", "\\[segment\\]\n", "[segment]\nbinz = 3\n", "segment.binz: unknown key"},
      {"wrong_type", "bins = 9", "bins = \"nine\"", "segment.bins: \"nine\": expected an integer (allowed 1..256)"},
      {"out_of_range", "port = 47800", "port = 70000", "output.port: 70000: out of range (allowed 1..65535)"},
      {"bad_choice", "queue_kind = \"freshest\"", "queue_kind = \"newest\"", "expected one of lossless, freshest"},
      {"bad_toml", "\\[fusion\\]", "[fusion", ":"},
      {"missing_photo", "demo/graf.ppm", "demo/nothere.ppm", "nothere.ppm"},
      {"negative_priority", "sift      = \\{ cpu = -1, priority = 0", "sift      = { cpu = -1, priority = -5",
       "threads.sift.priority: -5: out of range (allowed 0..99)"},
  };
  const std::string dir = temp_dir("badcfg");
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string file = dir + "/" + c.name + ".toml";
    const std::string text = std::regex_replace(demo_text(), std::regex(c.from), c.to);
    ASSERT_NE(text, demo_text()) << "the case did not change the file";
    write_file(file, text);
    std::map<std::string, std::string> env{{"RANGESIFT__DAEMON__STATUS_SOCKET", "\"" + dir + "/s.sock\""}};
    Subprocess d({kDaemon, "--config", file}, env, dir + "/out", dir + "/err");
    const int rc = d.wait(10000);
    const std::string err = read_file(dir + "/err");
    EXPECT_NE(rc, 0) << err;
    EXPECT_NE(rc, -1) << "still running";
    EXPECT_NE(err.find(c.message), std::string::npos) << err;
    if (std::string(c.name) != "missing_photo") {
      EXPECT_NE(err.find(file), std::string::npos) << "the message names the file: " << err;
      EXPECT_FALSE(std::filesystem::exists(dir + "/s.sock")) << "nothing may start on a bad config";
      Subprocess check({kCli, "config", "check", file}, {}, dir + "/out", dir + "/err2");
      EXPECT_EQ(check.wait(5000), 2);
      EXPECT_NE(read_file(dir + "/err2").find(c.message), std::string::npos);
    }
  }
  // An environment override is validated like a file key and named in the message.
  const std::string good = dir + "/good.toml";
  write_file(good, demo_text());
  Subprocess check({kCli, "config", "check", good}, {{"RANGESIFT__SEGMENT__BINS", "0"}}, dir + "/out", dir + "/err3");
  EXPECT_EQ(check.wait(5000), 2);
  EXPECT_NE(read_file(dir + "/err3").find("RANGESIFT__SEGMENT__BINS=0 (environment): segment.bins: 0: out of range"),
            std::string::npos)
      << read_file(dir + "/err3");
  Subprocess ok({kCli, "config", "check", good}, {{"RANGESIFT__SEGMENT__BINS", "12"}}, dir + "/out", dir + "/err4");
  EXPECT_EQ(ok.wait(5000), 0) << read_file(dir + "/err4");
}

TEST(Daemon, IndependentPythonClientDecodesWhatListenPrints) {
  DaemonRun run("udp", 2);
  Subprocess d({kDaemon, "--config", kDemoConfig}, run.env, run.dir + "/d.out", run.dir + "/d.err");
  ASSERT_TRUE(wait_results(run.socket, 15000)) << read_file(run.dir + "/d.err");
  const std::string port = run.env["RANGESIFT__OUTPUT__PORT"];
  // listen first (it loads the database), the independent client once listen prints: both then see the same datagrams.
  Subprocess listen({kCli, "listen", "--config", kDemoConfig, "--json", "--count", "300"}, run.env, run.dir + "/l.out",
                    run.dir + "/l.err");
  for (int i = 0; i < 200 && read_file(run.dir + "/l.out").empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  Subprocess py({"/usr/bin/python3", kDecoder, port, "60"}, {}, run.dir + "/py.out", run.dir + "/py.err");
  EXPECT_EQ(py.wait(20000), 0) << read_file(run.dir + "/py.err");
  EXPECT_EQ(listen.wait(30000), 0) << read_file(run.dir + "/l.err");
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(2000), 0);

  // Key fields by sequence number, as each side printed them.
  auto fields = [](const std::string& text, bool ours) {
    std::map<long, std::string> out;
    std::stringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
      auto num = [&](const std::string& k) {
        const auto p = line.find("\"" + k + "\":");
        return p == std::string::npos ? std::string("?") : std::to_string(std::atoll(line.c_str() + p + k.size() + 3));
      };
      auto real = [&](const std::string& k) {
        const auto p = line.find("\"" + k + "\":");
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.1f",
                      p == std::string::npos ? -1.0 : std::atof(line.c_str() + p + k.size() + 3));
        return std::string(buf);
      };
      const long seq = std::atol(num("seq").c_str());
      std::string box;
      if (ours) {
        const auto p = line.find("\"box\":[");
        int x = 0, y = 0, w = 0, h = 0;
        std::sscanf(line.c_str() + p + 7, "%d,%d,%d,%d", &x, &y, &w, &h);
        box = std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(w) + "," + std::to_string(h);
      } else {
        box = num("x") + "," + num("y") + "," + num("w") + "," + num("h");
      }
      out[seq] = num("sid") + "|" + num("frame") + "|" + num("object_id") + "|" + num("votes") + "|" +
                 num("runner_up_votes") + "|" + num("descriptors") + "|" + box + "|" + real("range_mm") + "|" +
                 num("t_capture_ns") + "|" + num("t_publish_ns");
    }
    return out;
  };
  const auto ours = fields(read_file(run.dir + "/l.out"), true);
  const auto theirs = fields(read_file(run.dir + "/py.out"), false);
  std::size_t common = 0;
  for (auto& [seq, v] : ours) {
    auto it = theirs.find(seq);
    if (it == theirs.end()) continue;
    ++common;
    EXPECT_EQ(v, it->second) << "seq " << seq;
  }
  EXPECT_GE(common, 30u) << "both clients should have seen most of the same datagrams";
  // listen names the objects from the database.
  EXPECT_NE(read_file(run.dir + "/l.out").find("\"object\":\""), std::string::npos);
}

// Recognition on the synthetic demo: >= 95 % of segments labelled right, by the generator's ground truth.
void expect_accuracy(const char* name, int port_offset, const std::map<std::string, std::string>& overrides) {
  DaemonRun run(name, port_offset);
  for (auto& [k, v] : overrides) run.env[k] = v;
  Subprocess d({kDaemon, "--config", kDemoConfig}, run.env, run.dir + "/out", run.dir + "/err");
  ASSERT_TRUE(wait_results(run.socket, 15000)) << read_file(run.dir + "/err");
  std::this_thread::sleep_for(std::chrono::seconds(6));
  const std::string j = status(run.socket);
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(2000), 0);
  const double segments = json_number(j, "gt_segments"), right = json_number(j, "gt_right");
  ASSERT_GE(segments, 40) << j;
  EXPECT_GE(right / segments, 0.95) << name << ": " << right << "/" << segments << "\n"
                                    << status(run.socket, "status") << j;
  std::printf("[ accuracy ] %s: %.0f/%.0f segments right (%.1f %%)\n", name, right, segments, 100 * right / segments);
}

TEST(Recognition, MultiOctaveOnTheDemoScene) { expect_accuracy("multi", 3, {}); }

TEST(Recognition, SingleOctaveWithRescaleOnTheDemoScene) {
  const std::string db = std::filesystem::path(kDemoConfig).parent_path().string() + "/demo/objects-1oct.rsdb";
  expect_accuracy("single", 4,
                  {{"RANGESIFT__SIFT__OCTAVES", "1"},
                   {"RANGESIFT__RESCALE__ENABLED", "true"},
                   {"RANGESIFT__SEARCH__DATABASE", "\"" + db + "\""}});
}

}  // namespace
}  // namespace rangesift::test
