#pragma once
// Helpers shared by the reliability tests: the daemon's status JSON read field by field, /proc samples of a
// process (RSS, open fds, threads), and the fault-matrix table each row adds itself to.
#include <dirent.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "daemon/status_server.hpp"
#include "subprocess.hpp"

namespace rangesift::test {

inline const std::string kDaemon = RANGESIFTD_PATH;
inline const std::string kCli = RANGESIFT_CLI_PATH;
inline const std::string kDemoConfig = RANGESIFT_DEMO_CONFIG_PATH;

inline int unique_port(int offset) { return 30000 + static_cast<int>(::getpid() % 2000) * 10 + offset; }

inline double json_number(const std::string& json, const std::string& key, std::size_t from = 0) {
  const auto pos = json.find("\"" + key + "\":", from);
  if (pos == std::string::npos) return -1;
  return std::atof(json.c_str() + pos + key.size() + 3);
}

// A number of one stage's object in the status JSON ("fps", "cycles", "drops", ...); -1 if absent.
inline double stage_number(const std::string& json, const std::string& stage, const std::string& key) {
  const auto pos = json.find("{\"name\":\"" + stage + "\"");
  if (pos == std::string::npos) return -1;
  const auto end = json.find('}', pos);
  const double v = json_number(json, key, pos);
  return json.find("\"" + key + "\":", pos) < end ? v : -1;
}

// The demo config with its relative paths made absolute, so a modified copy can live in a test's own directory.
inline std::string demo_text() {
  const std::string dir = std::filesystem::path(kDemoConfig).parent_path().string();
  return std::regex_replace(read_file(kDemoConfig), std::regex("\"demo/"), "\"" + dir + "/demo/");
}

inline std::string status(const std::string& socket, const std::string& request = "json") {
  auto r = daemon::status_request(socket, request, 2000);
  return r ? *r : std::string();
}

inline bool wait_results(const std::string& socket, int timeout_ms, double more_than = 0) {
  const Nanos end = monotonic_ns() + static_cast<Nanos>(timeout_ms) * 1'000'000;
  while (monotonic_ns() < end) {
    const std::string j = status(socket);
    if (!j.empty() && json_number(j, "results") > more_than) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

struct DaemonRun {
  std::string dir;
  std::string socket;
  std::map<std::string, std::string> env;
  DaemonRun(const std::string& name, int port_offset) : dir(temp_dir(name)), socket(dir + "/status.sock") {
    env["RANGESIFT__DAEMON__STATUS_SOCKET"] = "\"" + socket + "\"";
    env["RANGESIFT__OUTPUT__PORT"] = std::to_string(unique_port(port_offset));
    env["RANGESIFT_LOG"] = "info";
  }
  [[nodiscard]] std::string err() const { return read_file(dir + "/err"); }
};

inline std::size_t count_lines(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// One look at a process in /proc.
struct ProcSample {
  double rss_kib = -1;
  int fds = -1;
  int threads = -1;
};

inline int count_entries(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return -1;
  int n = 0;
  while (const dirent* e = ::readdir(d)) {
    if (e->d_name[0] != '.') ++n;
  }
  ::closedir(d);
  return n;
}

inline ProcSample sample_proc(pid_t pid) {
  ProcSample s;
  const std::string base = "/proc/" + std::to_string(pid);
  const std::string st = read_file(base + "/status");
  if (const auto p = st.find("VmRSS:"); p != std::string::npos) s.rss_kib = std::atof(st.c_str() + p + 6);
  s.fds = count_entries(base + "/fd");
  s.threads = count_entries(base + "/task");
  return s;
}

// The fault-matrix table: each test adds its row; the environment prints them all at the end.
struct Row {
  std::string fault, expected, observed;
  bool pass = true;
  // Records one check in the row and as a test failure if it does not hold.
  void check(bool ok, const std::string& what) {
    if (!ok) {
      pass = false;
      ADD_FAILURE() << fault << ": " << what;
    }
  }
};

inline std::vector<Row>& table() {
  static std::vector<Row> rows;
  return rows;
}

class TablePrinter : public ::testing::Environment {
 public:
  void TearDown() override {
    std::printf("\n| fault | expected | observed | pass |\n|---|---|---|---|\n");
    for (const auto& r : table())
      std::printf("| %s | %s | %s | %s |\n", r.fault.c_str(), r.expected.c_str(), r.observed.c_str(),
                  r.pass ? "PASS" : "FAIL");
    std::fflush(stdout);
  }
};

}  // namespace rangesift::test
