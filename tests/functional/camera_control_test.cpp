// rangesiftd as a subprocess with a real Aravis camera driver on Aravis' in-process Fake camera (no network) as its
// colour camera and a synthetic range camera: `rangesift camera set/get` reach the camera through the control
// socket and the camera's capture thread, the value is read back from the camera's registers, bad requests get
// their error and the daemon keeps running; SIGHUP applies a changed exposure and names the keys that need a
// restart (log, `reload` reply and the status table).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <regex>

#include "daemon/status_server.hpp"
#include "subprocess.hpp"

namespace rangesift::test {
namespace {

const std::string kDaemon = RANGESIFTD_PATH;
const std::string kCli = RANGESIFT_CLI_PATH;
const std::string kDemoConfig = RANGESIFT_DEMO_CONFIG_PATH;

// The demo config (absolute photo paths), its colour camera replaced by Aravis' Fake_1.
std::string fake_colour_config(const std::string& exposure_us, const std::string& width) {
  const std::string dir = std::filesystem::path(kDemoConfig).parent_path().string();
  std::string text = std::regex_replace(read_file(kDemoConfig), std::regex("\"demo/"), "\"" + dir + "/demo/");
  const std::string synthetic_colour =
      "name = \"colour\"\nrole = \"colour\"\ndriver = \"synthetic\"\nwidth = 640\nheight = 480\nfps = 15\n"
      "[camera.params]\nhfov_deg = 60\njitter_ms = 2\nlatency_ms = 8\ncolour_noise = 2\n";
  const auto pos = text.find(synthetic_colour);
  if (pos == std::string::npos) return {};
  text.replace(pos, synthetic_colour.size(),
               "name = \"colour\"\nrole = \"colour\"\ndriver = \"aravis\"\ndevice = \"Fake_1\"\nwidth = " + width +
                   "\nheight = 480\nfps = 15\nexposure_us = " + exposure_us + "\n");
  return text;
}

struct Cli {
  int rc = -1;
  std::string out, err;
};

Cli cli(const std::string& dir, const std::vector<std::string>& args) {
  std::vector<std::string> argv{kCli};
  argv.insert(argv.end(), args.begin(), args.end());
  Subprocess p(argv, {}, dir + "/cli.out", dir + "/cli.err");
  Cli c;
  c.rc = p.wait(20000);
  c.out = read_file(dir + "/cli.out");
  c.err = read_file(dir + "/cli.err");
  return c;
}

double number(const std::string& s) { return s.empty() ? std::nan("") : std::atof(s.c_str()); }

// Polls `request` on the status socket until the reply contains `what` (generous: a loaded CI machine).
bool wait_reply(const std::string& socket, const std::string& request, const std::string& what, int timeout_ms) {
  const Nanos end = monotonic_ns() + static_cast<Nanos>(timeout_ms) * 1'000'000;
  while (monotonic_ns() < end) {
    auto r = daemon::status_request(socket, request, 5000);
    if (r && r->find(what) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

TEST(CameraControl, SetGetAndSighupOnAnAravisFakeCamera) {
  const std::string dir = temp_dir("camctl");
  const std::string socket = dir + "/status.sock";
  const std::string file = dir + "/rangesift.toml";
  const std::string text = fake_colour_config("2000", "640");
  ASSERT_FALSE(text.empty()) << "the demo config's colour camera block changed: update this test";
  write_file(file, text);
  const std::map<std::string, std::string> env{{"RANGESIFT__DAEMON__STATUS_SOCKET", "\"" + socket + "\""},
                                               {"RANGESIFT__OUTPUT__PORT", std::to_string(21000 + ::getpid() % 20000)},
                                               {"RANGESIFT__DAEMON__STARTUP_TIMEOUT_MS", "60000"},
                                               {"RANGESIFT_LOG", "info"}};
  Subprocess d({kDaemon, "--config", file}, env, dir + "/out", dir + "/err");
  const std::string S = "--socket=" + socket;

  // The configured exposure, read back from the camera once its capture thread serves requests.
  Cli got;
  const Nanos end = monotonic_ns() + 60'000'000'000;
  while (monotonic_ns() < end && d.running()) {
    got = cli(dir, {"camera", "get", "colour", "exposure_us", S});
    if (got.rc == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ASSERT_EQ(got.rc, 0) << got.err << read_file(dir + "/err");
  EXPECT_DOUBLE_EQ(number(got.out), 2000) << got.out;

  // set: applied by the capture thread, answered with the value the camera now holds.
  Cli set = cli(dir, {"camera", "set", "colour", "exposure_us", "5000", S});
  ASSERT_EQ(set.rc, 0) << set.err;
  EXPECT_DOUBLE_EQ(number(set.out), 5000) << set.out;
  got = cli(dir, {"camera", "get", "colour", "integration_time_us", S});
  ASSERT_EQ(got.rc, 0) << got.err;
  EXPECT_DOUBLE_EQ(number(got.out), 5000);
  // A GenICam feature by name.
  set = cli(dir, {"camera", "set", "colour", "GainRaw", "3", S});
  ASSERT_EQ(set.rc, 0) << set.err;
  EXPECT_DOUBLE_EQ(number(cli(dir, {"camera", "get", "colour", "GainRaw", S}).out), 3);

  // Bad requests: each its own error, nothing changes, the daemon keeps running.
  struct Bad {
    std::vector<std::string> args;
    std::string message;
  };
  const Bad bad[] = {
      {{"camera", "set", "nosuch", "exposure_us", "100", S}, "no camera named \"nosuch\" (cameras: colour, range)"},
      {{"camera", "set", "colour", "NoSuchKnob", "1", S}, "no such parameter or GenICam feature 'NoSuchKnob'"},
      {{"camera", "set", "colour", "exposure_us", "1e12", S}, "out of range (the camera allows"},
      {{"camera", "set", "range", "exposure_us", "100", S}, "not supported by synthetic"},
      {{"camera", "get", "colour", "NoSuchKnob", S}, "NoSuchKnob"},
  };
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.args[2] + " " + b.args[3]);
    const Cli c = cli(dir, b.args);
    EXPECT_EQ(c.rc, 1) << c.out << c.err;
    EXPECT_NE(c.err.find(b.message), std::string::npos) << c.err;
  }
  EXPECT_TRUE(d.running());
  got = cli(dir, {"camera", "get", "colour", "exposure_us", S});
  ASSERT_EQ(got.rc, 0) << got.err;
  EXPECT_DOUBLE_EQ(number(got.out), 5000) << "a refused value must not change the camera";

  // SIGHUP: a new exposure (runtime-settable: applied on the capture thread), a new bin count (runtime
  // parameter) and a new width (needs a restart: reported by key, not applied).
  std::string changed = fake_colour_config("7000", "320");
  changed = std::regex_replace(changed, std::regex("bins = 9"), "bins = 10");
  // ... and an exposure for the synthetic range camera, which has none: refused, named with its reason.
  changed = std::regex_replace(changed, std::regex("name = \"range\"\n"), "name = \"range\"\nexposure_us = 100\n");
  write_file(file, changed);
  d.signal(SIGHUP);
  ASSERT_TRUE(wait_reply(socket, "reload", "reload 1:", 30000)) << read_file(dir + "/err");
  auto reply = daemon::status_request(socket, "reload", 5000);
  ASSERT_TRUE(reply);
  EXPECT_NE(reply->find("applied segment.bins, camera[0].exposure_us"), std::string::npos) << *reply;
  EXPECT_NE(reply->find("needs a restart (not applied): camera[0].width"), std::string::npos) << *reply;
  EXPECT_NE(reply->find("NOT applied (refused) camera[1].exposure_us: range: parameter \"exposure_us\" not supported"),
            std::string::npos)
      << *reply;
  got = cli(dir, {"camera", "get", "colour", "exposure_us", S});
  ASSERT_EQ(got.rc, 0) << got.err;
  EXPECT_DOUBLE_EQ(number(got.out), 7000) << "SIGHUP did not reach the camera";
  auto table = daemon::status_request(socket, "status", 5000);
  ASSERT_TRUE(table);
  EXPECT_NE(table->find("last reload 1:"), std::string::npos) << *table;
  EXPECT_NE(table->find("camera[0].width"), std::string::npos) << *table;
  EXPECT_NE(read_file(dir + "/err").find("needs a restart (not applied): camera[0].width"), std::string::npos);

  // A second SIGHUP with the same file: what is not in force is named again; nothing else.
  d.signal(SIGHUP);
  ASSERT_TRUE(wait_reply(socket, "reload", "reload 2:", 30000)) << read_file(dir + "/err");
  reply = daemon::status_request(socket, "reload", 5000);
  ASSERT_TRUE(reply);
  EXPECT_EQ(*reply,
            "reload 2: NOT applied (refused) camera[1].exposure_us: range: parameter \"exposure_us\" not supported by "
            "synthetic; needs a restart (not applied): camera[0].width\n");

  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(5000), 0) << read_file(dir + "/err");
}

}  // namespace
}  // namespace rangesift::test
