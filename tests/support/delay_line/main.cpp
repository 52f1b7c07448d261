// rangesift_delay_line: a userspace stand-in for `tc qdisc ... netem delay D loss P` where the kernel has no sch_netem
// (README.md here). Two TAP devices, each optionally created inside a named network namespace (/run/netns/NAME);
// every Ethernet frame read from one is written to the other after the delay (+ jitter), unless lost (seeded
// Bernoulli) or dropped (queue full). Both directions, order kept per direction. A test-support tool, not shipped.
//
// Signals: SIGTERM/SIGINT print the counters and exit 0; SIGUSR1 applies the configured shaping, SIGUSR2 forwards
// untouched again (--bypass starts that way), so a test can shape a link that is already carrying traffic.
#include <fcntl.h>
#include <linux/if.h>
#include <linux/if_tun.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/signalfd.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "delay_queue.hpp"

namespace {

using rangesift::delay_line::DelayQueue;
using rangesift::delay_line::Nanos;
using rangesift::delay_line::Shaping;

Nanos now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<Nanos>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// An owned file descriptor.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(Fd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  Fd& operator=(Fd&& o) noexcept {
    std::swap(fd_, o.fd_);
    return *this;
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  [[nodiscard]] int get() const { return fd_; }
  [[nodiscard]] bool ok() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

struct TapSpec {
  std::string option;  // "--tap-a" or "--tap-b", for messages
  std::string name;
  std::string netns;  // empty: this process's namespace
};

// Creates the TAP device (in its namespace, if any) and sets it up; the fd works from any namespace afterwards.
std::optional<Fd> open_tap(const TapSpec& t, std::string& error) {
  const std::string what = t.option + " " + t.name + (t.netns.empty() ? "" : " (netns " + t.netns + ")");
  Fd home;
  if (!t.netns.empty()) {
    home = Fd(::open("/proc/self/ns/net", O_RDONLY | O_CLOEXEC));
    Fd target(::open(("/run/netns/" + t.netns).c_str(), O_RDONLY | O_CLOEXEC));
    if (!home.ok() || !target.ok()) {
      error = what + ": cannot open /run/netns/" + t.netns + ": " + std::strerror(errno);
      return std::nullopt;
    }
    if (::setns(target.get(), CLONE_NEWNET) != 0) {
      error = what + ": setns: " + std::strerror(errno);
      return std::nullopt;
    }
  }
  // /dev/net/tun binds the device to the namespace it is opened in.
  Fd fd(::open("/dev/net/tun", O_RDWR | O_NONBLOCK | O_CLOEXEC));
  std::string err;
  if (!fd.ok()) {
    err = what + ": cannot open /dev/net/tun: " + std::strerror(errno);
  } else {
    ifreq ifr{};
    ifr.ifr_flags = IFF_TAP | IFF_NO_PI;
    std::strncpy(ifr.ifr_name, t.name.c_str(), IFNAMSIZ - 1);
    if (::ioctl(fd.get(), TUNSETIFF, &ifr) != 0) {
      err = what + ": TUNSETIFF: " + std::strerror(errno);
    } else {
      Fd sock(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0));
      ifreq up{};
      std::strncpy(up.ifr_name, t.name.c_str(), IFNAMSIZ - 1);
      if (!sock.ok() || ::ioctl(sock.get(), SIOCGIFFLAGS, &up) != 0) {
        err = what + ": SIOCGIFFLAGS: " + std::strerror(errno);
      } else {
        up.ifr_flags = static_cast<short>(up.ifr_flags | IFF_UP);
        if (::ioctl(sock.get(), SIOCSIFFLAGS, &up) != 0) err = what + ": cannot set it up: " + std::strerror(errno);
      }
    }
  }
  if (home.ok() && ::setns(home.get(), CLONE_NEWNET) != 0 && err.empty())
    err = what + ": cannot return to the original namespace: " + std::strerror(errno);
  if (!err.empty()) {
    error = err;
    return std::nullopt;
  }
  return fd;
}

struct Direction {
  const char* label;  // "a->b"
  int in = -1, out = -1;
  DelayQueue queue;
};

void print_counters(const Direction& d, const std::string& from, const std::string& to) {
  const auto& c = d.queue.counters();
  std::fprintf(stderr, "delay_line: %s (%s -> %s): forwarded %llu, lost %llu, dropped %llu, queued %zu\n", d.label,
               from.c_str(), to.c_str(), static_cast<unsigned long long>(c.forwarded),
               static_cast<unsigned long long>(c.lost), static_cast<unsigned long long>(c.dropped), d.queue.size());
}

// Reads what is waiting on d.in (bounded, so one busy direction cannot starve the other) into the queue.
// False on a read error other than "nothing more".
bool take_in(Direction& d, std::span<std::byte> buf, std::string& error) {
  for (int i = 0; i < 256; ++i) {
    const ssize_t n = ::read(d.in, buf.data(), buf.size());
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) return true;
      error = std::string("read: ") + std::strerror(errno);
      return false;
    }
    d.queue.push(std::span<const std::byte>(buf.data(), static_cast<std::size_t>(n)), now_ns());
  }
  return true;
}

void release_due(Direction& d, Nanos now) {
  for (auto f = d.queue.due(now); !f.empty(); f = d.queue.due(now)) {
    // A TAP write hands the frame to the far end's stack at once; one it refuses (device down) is dropped.
    if (::write(d.out, f.data(), f.size()) == static_cast<ssize_t>(f.size()))
      d.queue.forwarded();
    else
      d.queue.refused();
    d.queue.pop();
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Userspace netem: forwards Ethernet frames between two TAP devices with delay, jitter and loss"};
  TapSpec a{"--tap-a", "", ""}, b{"--tap-b", "", ""};
  double delay_ms = 0, jitter_ms = 0, loss = 0;
  std::uint64_t seed = 1;
  std::size_t queue = 4096;
  bool bypass = false;
  const auto name_ok = [](const std::string& s) -> std::string {
    if (s.empty() || s.size() >= IFNAMSIZ) return "interface name '" + s + "' must have 1 to 15 characters";
    if (s.find_first_of("/ \t:") != std::string::npos) return "interface name '" + s + "' has a '/', ':' or blank";
    return {};
  };
  app.add_option("--tap-a", a.name, "TAP device of side A")->required()->check(name_ok);
  app.add_option("--ns-a", a.netns, "create it in this named network namespace (/run/netns/NAME)");
  app.add_option("--tap-b", b.name, "TAP device of side B")->required()->check(name_ok);
  app.add_option("--ns-b", b.netns, "create it in this named network namespace (/run/netns/NAME)");
  app.add_option("--delay-ms", delay_ms, "one-way delay, each direction")->check(CLI::Range(0.0, 60000.0));
  app.add_option("--jitter-ms", jitter_ms, "uniform jitter +-J ms (order is kept)")->check(CLI::Range(0.0, 60000.0));
  app.add_option("--loss", loss, "loss probability per frame, 0..1")->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", seed, "seed of the loss and jitter draws");
  app.add_option("--queue", queue, "frames held per direction; more are dropped")->check(CLI::Range(1, 1'000'000));
  app.add_flag("--bypass", bypass, "forward untouched until SIGUSR1 (SIGUSR2: untouched again)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "rangesift_delay_line: %s\n", e.what());
    return 2;
  }
  if (a.name == b.name && a.netns == b.netns) {
    std::fprintf(stderr, "rangesift_delay_line: --tap-a and --tap-b are both '%s' in the same namespace\n",
                 a.name.c_str());
    return 2;
  }
  if (jitter_ms > delay_ms) {
    std::fprintf(stderr, "rangesift_delay_line: --jitter-ms %g exceeds --delay-ms %g\n", jitter_ms, delay_ms);
    return 2;
  }

  // Signals through a signalfd, so the poll loop sees them; blocked before anything can arrive.
  sigset_t sigs;
  sigemptyset(&sigs);
  for (int s : {SIGTERM, SIGINT, SIGUSR1, SIGUSR2}) sigaddset(&sigs, s);
  sigprocmask(SIG_BLOCK, &sigs, nullptr);
  Fd sigfd(::signalfd(-1, &sigs, SFD_NONBLOCK | SFD_CLOEXEC));

  std::string error;
  auto fa = open_tap(a, error);
  std::optional<Fd> fb;
  if (fa) fb = open_tap(b, error);
  if (!fa || !fb || !sigfd.ok()) {
    std::fprintf(stderr, "rangesift_delay_line: %s\n", error.empty() ? "signalfd failed" : error.c_str());
    return 1;
  }
  const Shaping shaped{static_cast<Nanos>(delay_ms * 1e6), static_cast<Nanos>(jitter_ms * 1e6), loss};
  Direction ab{"a->b", fa->get(), fb->get(), DelayQueue(queue, seed)};
  Direction ba{"b->a", fb->get(), fa->get(), DelayQueue(queue, seed ^ 0x9e3779b97f4a7c15ULL)};
  auto apply = [&](bool on) {
    ab.queue.set_shaping(on ? shaped : Shaping{});
    ba.queue.set_shaping(on ? shaped : Shaping{});
    std::printf("%s\n", on ? "shaping on" : "bypass");
    std::fflush(stdout);
  };
  std::printf("ready %s %s\n", a.name.c_str(), b.name.c_str());
  apply(!bypass);

  std::vector<std::byte> buf(65536);  // one frame at a time, allocated once
  int rc = 0;
  for (bool running = true; running;) {
    // Sleep until a frame is due or something arrives; no timeout when both queues are empty.
    const Nanos now = now_ns();
    std::optional<Nanos> next;
    for (const Direction* d : {&ab, &ba})
      if (!d->queue.empty()) next = std::min(next.value_or(d->queue.next_due()), d->queue.next_due());
    timespec ts{};
    if (next) {
      const Nanos wait = std::max<Nanos>(*next - now, 0);
      ts = {static_cast<time_t>(wait / 1'000'000'000), static_cast<long>(wait % 1'000'000'000)};
    }
    std::array<pollfd, 3> p{{{ab.in, POLLIN, 0}, {ba.in, POLLIN, 0}, {sigfd.get(), POLLIN, 0}}};
    if (::ppoll(p.data(), p.size(), next ? &ts : nullptr, nullptr) < 0 && errno != EINTR) {
      std::fprintf(stderr, "rangesift_delay_line: ppoll: %s\n", std::strerror(errno));
      rc = 1;
      break;
    }
    for (int i = 0; i < 2 && running; ++i) {
      Direction& d = i == 0 ? ab : ba;
      if ((p[static_cast<std::size_t>(i)].revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) {
        std::fprintf(stderr, "rangesift_delay_line: %s: device gone (its namespace deleted?)\n",
                     (i == 0 ? a : b).name.c_str());
        running = false;
        rc = 1;
      } else if ((p[static_cast<std::size_t>(i)].revents & POLLIN) != 0 && !take_in(d, buf, error)) {
        std::fprintf(stderr, "rangesift_delay_line: %s: %s\n", (i == 0 ? a : b).name.c_str(), error.c_str());
        running = false;
        rc = 1;
      }
    }
    if ((p[2].revents & POLLIN) != 0) {
      signalfd_siginfo si{};
      while (::read(sigfd.get(), &si, sizeof si) == static_cast<ssize_t>(sizeof si)) {
        if (si.ssi_signo == SIGUSR1 || si.ssi_signo == SIGUSR2)
          apply(si.ssi_signo == SIGUSR1);
        else
          running = false;
      }
    }
    const Nanos t = now_ns();
    release_due(ab, t);
    release_due(ba, t);
  }
  print_counters(ab, a.name, b.name);
  print_counters(ba, b.name, a.name);
  return rc;
}
