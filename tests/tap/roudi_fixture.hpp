#pragma once
// Starts and kills a real iox-roudi for a test, and runs helper processes with their stdout readable.
// Tests that use it hold the CTest resource lock "roudi" (RouDi has one well-known socket per host).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "tap/roudi.hpp"

extern char** environ;

namespace rangesift::tap::testing {

inline constexpr const char* kTestRoudiConfig = RANGESIFT_SOURCE_DIR "/tests/tap/roudi_test.toml";

// A child process; killed (SIGKILL) and reaped when destroyed.
class Child {
 public:
  Child() = default;
  Child(const std::vector<std::string>& argv, bool capture_stdout) {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    int fds[2] = {-1, -1};
    if (capture_stdout && pipe2(fds, O_CLOEXEC) == 0) {
      posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
    }
    if (posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    if (fds[1] >= 0) {
      close(fds[1]);
      out_ = fdopen(fds[0], "r");
    }
  }
  Child(Child&& o) noexcept : pid_(o.pid_), out_(o.out_) {
    o.pid_ = -1;
    o.out_ = nullptr;
  }
  Child& operator=(Child&& o) noexcept {
    kill_now();
    pid_ = o.pid_;
    out_ = o.out_;
    o.pid_ = -1;
    o.out_ = nullptr;
    return *this;
  }
  ~Child() { kill_now(); }

  [[nodiscard]] pid_t pid() const { return pid_; }
  [[nodiscard]] bool running() const { return pid_ > 0 && ::kill(pid_, 0) == 0; }
  // One line of the child's stdout (without the newline); empty at end of output.
  std::string line() {
    char buf[512];
    if (out_ == nullptr || std::fgets(buf, sizeof buf, out_) == nullptr) return {};
    std::string s(buf);
    if (!s.empty() && s.back() == '\n') s.pop_back();
    return s;
  }
  // Reads lines until one starts with `prefix` (or output ends).
  std::string line_starting(const std::string& prefix) {
    for (;;) {
      auto l = line();
      if (l.empty() || l.rfind(prefix, 0) == 0) return l;
    }
  }
  void kill_now(int sig = SIGKILL) {
    if (pid_ > 0) {
      ::kill(pid_, sig);
      int st = 0;
      waitpid(pid_, &st, 0);
      pid_ = -1;
    }
    if (out_ != nullptr) {
      std::fclose(out_);
      out_ = nullptr;
    }
  }

 private:
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
};

// Waits up to `timeout_ns` for `cond`.
template <class F>
bool eventually(F&& cond, Nanos timeout_ns = 10'000'000'000) {
  const Nanos end = monotonic_ns() + timeout_ns;
  while (monotonic_ns() < end) {
    if (cond()) return true;
    sleep_until_ns(monotonic_ns() + 20'000'000);
  }
  return cond();
}

// iox-roudi with the given config; killed with SIGKILL (a graceful stop would SIGTERM the test process, which
// is registered with it).
inline Child start_roudi(const std::string& config = kTestRoudiConfig) {
  ::unlink("/tmp/roudi");
  Child roudi({"/usr/bin/iox-roudi", "-c", config, "-m", "on", "-l", "warning"}, false);
  eventually([] { return roudi_present(); });
  return roudi;
}

}  // namespace rangesift::tap::testing
