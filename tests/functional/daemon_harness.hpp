#pragma once
// What every test that runs rangesiftd as a subprocess needs: the binaries and demo config from CMake, a status
// socket and a UDP port of its own (DaemonRun), and the status JSON read field by field.
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <string>
#include <thread>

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
  // systemd's watchdog on `notify_socket`, with periods short enough that a test sees stalls and recoveries in
  // about a second (ping 100 ms, stall 300 ms, limit 700 ms, recovery checks every 200 ms).
  void fast_watchdog(const std::string& notify_socket) {
    env["NOTIFY_SOCKET"] = notify_socket;
    env["RANGESIFT__WATCHDOG__PERIOD_MS"] = "100";
    env["RANGESIFT__WATCHDOG__STALL_MS"] = "300";
    env["RANGESIFT__WATCHDOG__LIMIT_MS"] = "700";
    env["RANGESIFT__WATCHDOG__RECOVER_INTERVAL_MS"] = "200";
  }
};

}  // namespace rangesift::test
