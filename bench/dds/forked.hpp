#pragma once
// A child process forked now, before the bench has any DDS entity or thread (Cyclone delivers inside one process
// without its transports, and its threads do not survive a fork), that runs `body` only when told (go()): the
// transport rows' echo processes, and the shared-memory rows (iceoryx registers a process with RouDi and deregisters
// it only at its exit, so they run in a process of their own that ends before RouDi is stopped). The destructor asks
// it to stop (SIGTERM, blocked in the child so that stop_requested() sees it) and reaps it. The child leaves with
// exit(), not _exit(): static destructors deregister it from RouDi (a process gone while registered makes RouDi's own
// shutdown fail).
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <functional>

#include "base/clock.hpp"

namespace rangesift::bench {

inline constexpr Nanos kEchoLifetimeNs = 600'000'000'000;  // an echo outliving a crashed bench ends by itself

// In the child (SIGTERM is blocked there, so it stays pending): the bench asked it to stop.
inline bool stop_requested() {
  sigset_t pending;
  return sigpending(&pending) == 0 && sigismember(&pending, SIGTERM) == 1;
}

class Forked {
 public:
  explicit Forked(const std::function<int()>& body) {
    int fds[2];
    if (pipe(fds) != 0) return;
    std::fflush(stdout);  // the child must not flush the parent's buffered output again
    pid_ = fork();
    if (pid_ == 0) {
      close(fds[1]);
      sigset_t term;
      sigemptyset(&term);
      sigaddset(&term, SIGTERM);
      sigprocmask(SIG_BLOCK, &term, nullptr);
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      char go = 0;
      const bool told = read(fds[0], &go, 1) == 1;
      if (!told) _exit(0);  // never told to go: nothing of its own to clean up
      std::exit(body());
    }
    close(fds[0]);
    go_fd_ = fds[1];
  }
  Forked(const Forked&) = delete;
  Forked& operator=(const Forked&) = delete;
  ~Forked() {
    if (go_fd_ >= 0) close(go_fd_);  // a child never told to go exits
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
  }
  [[nodiscard]] bool ok() const { return pid_ > 0 && go_fd_ >= 0; }
  bool go() const { return write(go_fd_, "g", 1) == 1; }
  // Waits for the child to end by itself: its exit status (1 if it did not exit normally).
  int wait() {
    int status = 0;
    const bool reaped = pid_ > 0 && waitpid(pid_, &status, 0) == pid_;
    pid_ = -1;
    return reaped && WIFEXITED(status) ? WEXITSTATUS(status) : 1;
  }

 private:
  pid_t pid_ = -1;
  int go_fd_ = -1;
};

}  // namespace rangesift::bench
