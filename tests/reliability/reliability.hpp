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

#include "daemon_harness.hpp"

namespace rangesift::test {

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
