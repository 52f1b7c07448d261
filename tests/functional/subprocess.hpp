#pragma once
// Test helpers: a child process with its own environment and captured stderr/stdout files, a systemd-style
// NOTIFY_SOCKET the test owns, and small file utilities. Functional tests only.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "base/clock.hpp"

extern char** environ;

namespace rangesift::test {

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_file(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// A fresh directory per test under /tmp.
inline std::string temp_dir(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / ("rsft-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

class Subprocess {
 public:
  // env: extra KEY=VALUE entries on top of this process's environment (RANGESIFT__* of ours are not inherited).
  Subprocess(std::vector<std::string> argv, const std::map<std::string, std::string>& env, const std::string& out_file,
             const std::string& err_file) {
    std::vector<std::string> envs;
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string_view v(*e);
      if (v.starts_with("RANGESIFT__") || v.starts_with("NOTIFY_SOCKET=") || v.starts_with("WATCHDOG_")) continue;
      envs.emplace_back(v);
    }
    for (auto& [k, v] : env) envs.push_back(k + "=" + v);
    std::vector<char*> args, envp;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    for (auto& e : envs) envp.push_back(e.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), envp.data()) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  Subprocess(const Subprocess&) = delete;
  Subprocess& operator=(const Subprocess&) = delete;
  ~Subprocess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  [[nodiscard]] pid_t pid() const { return pid_; }
  void signal(int sig) const { ::kill(pid_, sig); }
  // Exit status if it exited within timeout_ms, else -1 (still running). -2: killed by a signal.
  int wait(int timeout_ms) {
    if (exited_) return status_;
    const Nanos end = monotonic_ns() + static_cast<Nanos>(timeout_ms) * 1'000'000;
    for (;;) {
      int st = 0;
      if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        exited_ = true;
        status_ = WIFEXITED(st) ? WEXITSTATUS(st) : -2;
        return status_;
      }
      if (monotonic_ns() > end) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  [[nodiscard]] bool running() { return wait(0) == -1; }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = -1;
};

// The systemd side of sd_notify: a unix datagram socket; every message is kept with its arrival time.
class NotifySocket {
 public:
  explicit NotifySocket(std::string path) : path_(std::move(path)) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path_.c_str(), sizeof a.sun_path - 1);
    ::unlink(path_.c_str());
    ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    timeval tv{0, 50'000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    thread_ = std::thread([this] {
      char buf[4096];
      while (!stop_) {
        const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
        if (n <= 0) continue;
        std::lock_guard lock(mu_);
        std::string msg(buf, static_cast<std::size_t>(n));
        // One datagram may carry several assignments, one per line.
        std::stringstream lines(msg);
        for (std::string line; std::getline(lines, line);) messages_.emplace_back(monotonic_ns(), line);
      }
    });
  }
  ~NotifySocket() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  [[nodiscard]] const std::string& path() const { return path_; }
  std::vector<std::pair<Nanos, std::string>> messages() {
    std::lock_guard lock(mu_);
    return messages_;
  }
  // Times of messages equal to `what` (e.g. "WATCHDOG=1").
  std::vector<Nanos> times(const std::string& what) {
    std::vector<Nanos> t;
    for (auto& [ts, m] : messages()) {
      if (m == what) t.push_back(ts);
    }
    return t;
  }
  bool wait_for(const std::string& what, int timeout_ms) {
    const Nanos end = monotonic_ns() + static_cast<Nanos>(timeout_ms) * 1'000'000;
    while (monotonic_ns() < end) {
      if (!times(what).empty()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::mutex mu_;
  std::vector<std::pair<Nanos, std::string>> messages_;
  std::thread thread_;
};

}  // namespace rangesift::test
