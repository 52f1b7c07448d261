// The delay line (README.md): its queue on its own (order, delay, overflow, seeded loss), then the program between
// this test's private network namespace and a named one it creates: UDP echo round trips take at least twice the
// configured delay and still arrive, loss is roughly the configured rate, jitter does not reorder, SIGUSR1 shapes a
// link that is already up, it sleeps when idle, and bad options are rejected naming the option.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <memory>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "netns.hpp"
#include "subprocess.hpp"
#include "support/delay_line/delay_queue.hpp"
#include "support/eventually.hpp"

namespace rangesift::test {
namespace {

using delay_line::DelayQueue;
using delay_line::Push;
using delay_line::Shaping;
constexpr Nanos kMs = 1'000'000;

std::vector<std::byte> frame(std::uint8_t tag, std::size_t n = 60) { return std::vector<std::byte>(n, std::byte{tag}); }

TEST(DelayQueue, ReleasesInOrderNotBeforeTheDelayEvenWithJitter) {
  DelayQueue q(64, 3);
  q.set_shaping({10 * kMs, 9 * kMs, 0.0});
  for (std::uint8_t i = 0; i < 50; ++i) ASSERT_EQ(q.push(frame(i), i * kMs), Push::queued);
  Nanos last = 0;
  for (std::uint8_t i = 0; i < 50; ++i) {
    ASSERT_FALSE(q.empty());
    const Nanos due = q.next_due();
    EXPECT_GE(due, i * kMs + 1 * kMs) << "delay - jitter at least";
    EXPECT_GE(due, last) << "never ahead of the frame before";
    EXPECT_TRUE(q.due(due - 1).empty());
    auto f = q.due(due);
    ASSERT_EQ(f.size(), 60u);
    EXPECT_EQ(f[0], std::byte{i}) << "FIFO";
    last = due;
    q.pop();
    q.forwarded();
  }
  EXPECT_EQ(q.counters().forwarded, 50u);
}

TEST(DelayQueue, FullQueueAndOversizedFramesAreDroppedAndCounted) {
  DelayQueue q(4, 1);
  q.set_shaping({kMs, 0, 0.0});
  for (std::uint8_t i = 0; i < 6; ++i) q.push(frame(i), 0);
  EXPECT_EQ(q.size(), 4u);
  EXPECT_EQ(q.counters().dropped, 2u);
  q.pop();
  EXPECT_EQ(q.push(frame(9, DelayQueue::kMaxFrame + 1), 0), Push::dropped);
  EXPECT_EQ(q.push(frame(9, 0), 0), Push::dropped);
  EXPECT_EQ(q.push(frame(9), 0), Push::queued);
  EXPECT_EQ(q.counters().dropped, 4u);
}

TEST(DelayQueue, LossIsTheConfiguredRateAndRepeatableForASeed) {
  auto pattern = [](std::uint64_t seed) {
    DelayQueue q(16, seed);
    q.set_shaping({0, 0, 0.25});
    std::vector<bool> lost;
    for (int i = 0; i < 4000; ++i) {
      lost.push_back(q.push(frame(1), 0) == Push::lost);
      if (!q.empty()) q.pop();
    }
    return lost;
  };
  const auto a = pattern(42), b = pattern(42), c = pattern(43);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  const auto n = std::count(a.begin(), a.end(), true);
  EXPECT_GT(n, 800);  // 1000 expected, sd 27
  EXPECT_LT(n, 1200);
}

// ---- the program, between this process's private namespace (side A) and a named namespace (side B) ----

const std::string kIp = "/usr/sbin/ip";
int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

// A UDP socket bound to addr:port, created in the named namespace `ns` (empty: this one).
int udp_socket(const std::string& ns, const char* addr, std::uint16_t port) {
  int home = -1;
  if (!ns.empty()) {
    home = ::open("/proc/self/ns/net", O_RDONLY | O_CLOEXEC);
    const int target = ::open(("/run/netns/" + ns).c_str(), O_RDONLY | O_CLOEXEC);
    if (home < 0 || target < 0 || ::setns(target, CLONE_NEWNET) != 0) return -1;
    ::close(target);
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (home >= 0) {
    if (::setns(home, CLONE_NEWNET) != 0) std::abort();  // the rest of the test would run in the wrong namespace
    ::close(home);
  }
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(port);
  inet_pton(AF_INET, addr, &sa.sin_addr);
  if (fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

bool send_to(int fd, const char* addr, std::uint16_t port, const void* data, std::size_t n) {
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(port);
  inet_pton(AF_INET, addr, &sa.sin_addr);
  return ::sendto(fd, data, n, 0, reinterpret_cast<sockaddr*>(&sa), sizeof sa) == static_cast<ssize_t>(n);
}

// One datagram within timeout_ms, its length (or -1).
ssize_t receive(int fd, void* buf, std::size_t n, int timeout_ms) {
  pollfd p{fd, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) != 1) return -1;
  return ::recv(fd, buf, n, 0);
}

class DelayLineLink : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::access("/dev/net/tun", R_OK | W_OK) != 0) GTEST_SKIP() << "no /dev/net/tun";
    if (!rangesift::testing::enter_private_netns()) GTEST_SKIP() << "no private network namespace";
    ns_ = "rsdl" + std::to_string(::getpid() % 100000);
    sh(kIp + " netns del " + ns_);
    ASSERT_EQ(sh(kIp + " netns add " + ns_), 0);
    ASSERT_EQ(sh(kIp + " -n " + ns_ + " link set lo up"), 0);
    dir_ = temp_dir("delay-line");
  }
  void TearDown() override {
    for (int fd : fds_) ::close(fd);
    line_.reset();  // its TAP devices go with its fds
    if (!ns_.empty()) sh(kIp + " netns del " + ns_);
  }

  // Starts the line dla (here, 10.81.0.1) <-> eth0 (in ns_, 10.81.0.2) and the two sockets.
  void start(std::vector<std::string> shaping) {
    std::vector<std::string> argv{DELAY_LINE_PATH, "--tap-a", "dla", "--tap-b", "eth0", "--ns-b", ns_};
    argv.insert(argv.end(), shaping.begin(), shaping.end());
    line_ = std::make_unique<Subprocess>(argv, std::map<std::string, std::string>{}, dir_ + "/out", dir_ + "/err");
    ASSERT_TRUE(eventually([&] { return read_file(dir_ + "/out").starts_with("ready"); }, 5000))
        << read_file(dir_ + "/err");
    ASSERT_EQ(sh(kIp + " addr add 10.81.0.1/24 dev dla"), 0);
    ASSERT_EQ(sh(kIp + " -n " + ns_ + " addr add 10.81.0.2/24 dev eth0"), 0);
    a_ = udp_socket("", "10.81.0.1", 7001);
    b_ = udp_socket(ns_, "10.81.0.2", 7002);
    ASSERT_GE(a_, 0);
    ASSERT_GE(b_, 0);
    fds_ = {a_, b_};
  }
  // A -> B -> A; the round trip in ms, or a negative value if it did not come back within timeout_ms.
  double echo(int timeout_ms = 3000) {
    char buf[64] = "ping";
    const Nanos t0 = monotonic_ns();
    if (!send_to(a_, "10.81.0.2", 7002, buf, 4)) return -1;
    if (receive(b_, buf, sizeof buf, timeout_ms) != 4) return -2;
    if (!send_to(b_, "10.81.0.1", 7001, buf, 4)) return -3;
    if (receive(a_, buf, sizeof buf, timeout_ms) != 4) return -4;
    return static_cast<double>(monotonic_ns() - t0) / 1e6;
  }
  std::string stop() {
    line_->signal(SIGTERM);
    EXPECT_EQ(line_->wait(5000), 0);
    return read_file(dir_ + "/err");
  }

  std::string ns_, dir_;
  std::unique_ptr<Subprocess> line_;
  int a_ = -1, b_ = -1;
  std::vector<int> fds_;
};

TEST_F(DelayLineLink, RoundTripTakesAtLeastTwiceTheDelayAndKeepsComing) {
  ASSERT_NO_FATAL_FAILURE(start({"--delay-ms", "30"}));
  for (int i = 0; i < 10; ++i) {
    const double rtt = echo();
    EXPECT_GE(rtt, 60.0) << "ping " << i << " (negative: no answer)";
    EXPECT_LT(rtt, 60.0 + 1000.0) << "ping " << i << ": stalled";
  }
  const std::string err = stop();
  EXPECT_NE(err.find("a->b (dla -> eth0): forwarded "), std::string::npos) << err;
  EXPECT_NE(err.find("b->a (eth0 -> dla): forwarded "), std::string::npos) << err;
}

TEST_F(DelayLineLink, JitterDoesNotReorder) {
  ASSERT_NO_FATAL_FAILURE(start({"--delay-ms", "10", "--jitter-ms", "9", "--seed", "5"}));
  ASSERT_GT(echo(), 0) << "ARP resolved, link up";
  constexpr int kN = 200;
  for (std::uint32_t i = 0; i < kN; ++i) ASSERT_TRUE(send_to(a_, "10.81.0.2", 7002, &i, sizeof i));
  std::vector<std::uint32_t> got;
  for (std::uint32_t v = 0; receive(b_, &v, sizeof v, 1000) == sizeof v;) got.push_back(v);
  ASSERT_EQ(got.size(), std::size_t{kN}) << "no loss configured";
  EXPECT_TRUE(std::is_sorted(got.begin(), got.end()));
  stop();
}

TEST_F(DelayLineLink, LossIsRoughlyTheConfiguredRateOnceShapingIsSwitchedOn) {
  ASSERT_NO_FATAL_FAILURE(start({"--loss", "0.3", "--seed", "11", "--bypass"}));
  // Bypassed: nothing lost (ARP resolves here, before loss could make it slow).
  for (int i = 0; i < 5; ++i) ASSERT_GT(echo(), 0) << "bypassed, ping " << i;
  line_->signal(SIGUSR1);
  ASSERT_TRUE(eventually([&] { return read_file(dir_ + "/out").find("shaping on") != std::string::npos; }, 2000));
  constexpr int kBursts = 20, kPerBurst = 50;
  int received = 0;
  for (int burst = 0; burst < kBursts; ++burst) {
    for (int i = 0; i < kPerBurst; ++i) ASSERT_TRUE(send_to(a_, "10.81.0.2", 7002, "x", 1));
    char c = 0;
    while (receive(b_, &c, 1, 100) == 1) ++received;
  }
  const double rate = 1.0 - received / static_cast<double>(kBursts * kPerBurst);
  EXPECT_GT(rate, 0.2) << received << " of " << kBursts * kPerBurst;
  EXPECT_LT(rate, 0.4) << received << " of " << kBursts * kPerBurst;
  const std::string err = stop();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(err, m, std::regex("a->b \\(dla -> eth0\\): forwarded (\\d+), lost (\\d+)"))) << err;
  const int lost = std::stoi(m[2]);
  // Every missing datagram was lost by the line (50 tiny ones cannot overflow the socket); a few more frames may be
  // the kernel's own (IPv6 neighbour discovery, MLD) on the same link.
  const int missing = kBursts * kPerBurst - received;
  EXPECT_GE(lost, missing);
  EXPECT_LE(lost, missing + 20);
  std::printf("loss 0.3: %d of %d received, line counted %d lost\n", received, kBursts * kPerBurst, lost);
}

TEST_F(DelayLineLink, OverflowingTheQueueDropsAndCountsTheRest) {
  ASSERT_NO_FATAL_FAILURE(start({"--delay-ms", "200", "--queue", "10"}));
  ASSERT_GT(echo(), 0) << "ARP resolved";
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(send_to(a_, "10.81.0.2", 7002, "x", 1));
  int received = 0;
  char c = 0;
  while (receive(b_, &c, 1, 600) == 1) ++received;
  EXPECT_GT(received, 0);
  EXPECT_LE(received, 10);
  const std::string err = stop();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(err, m, std::regex("a->b \\(dla -> eth0\\): forwarded \\d+, lost 0, dropped (\\d+)")))
      << err;
  EXPECT_GE(std::stoi(m[1]), 50 - received) << err;
}

TEST_F(DelayLineLink, SleepsWhenIdle) {
  ASSERT_NO_FATAL_FAILURE(start({"--delay-ms", "5"}));
  ASSERT_GT(echo(), 0);
  auto cpu_ticks = [&] {
    std::string stat = read_file("/proc/" + std::to_string(line_->pid()) + "/stat");
    std::istringstream in(stat.substr(stat.rfind(')') + 2));
    std::string f;
    long ticks = 0;
    for (int i = 3; i <= 15 && in >> f; ++i)
      if (i == 14 || i == 15) ticks += std::stol(f);  // utime + stime
    return ticks;
  };
  const long t0 = cpu_ticks();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  EXPECT_LT(cpu_ticks() - t0, sysconf(_SC_CLK_TCK) / 5) << "less than 20 % of a core over an idle second";
  stop();
}

// Bad input: exit status and one line naming the option (or the device / namespace).
TEST_F(DelayLineLink, BadOptionsAreRejectedNamingTheOption) {
  struct Case {
    std::vector<std::string> args;
    int rc;
    std::vector<std::string> says;
  };
  const std::vector<Case> cases{
      {{"--tap-a", "x0", "--tap-b", "x1", "--delay-ms", "-5"}, 2, {"--delay-ms"}},
      {{"--tap-a", "x0", "--tap-b", "x1", "--loss", "1.5"}, 2, {"--loss"}},
      {{"--tap-a", "x0", "--tap-b", "x1", "--delay-ms", "abc"}, 2, {"--delay-ms"}},
      {{"--tap-a", "x0", "--tap-b", "x1", "--delay-ms", "2", "--jitter-ms", "3"}, 2, {"--jitter-ms"}},
      {{"--tap-a", "x0"}, 2, {"--tap-b"}},
      {{"--tap-a", "a-name-far-too-long", "--tap-b", "x1"}, 2, {"--tap-a", "a-name-far-too-long"}},
      {{"--tap-a", "x0", "--tap-b", "x0"}, 2, {"--tap-a", "--tap-b", "x0"}},
      {{"--tap-a", "x0", "--tap-b", "x1", "--queue", "0"}, 2, {"--queue"}},
      {{"--tap-a", "x0", "--tap-b", "x1", "--ns-b", "rsdl-no-such-ns"}, 1, {"--tap-b", "x1", "rsdl-no-such-ns"}},
  };
  for (const auto& c : cases) {
    std::vector<std::string> argv{DELAY_LINE_PATH};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    std::string line;
    for (auto& a : c.args) line += a + " ";
    Subprocess p(argv, {}, dir_ + "/bad.out", dir_ + "/bad.err");
    EXPECT_EQ(p.wait(5000), c.rc) << line;
    const std::string err = read_file(dir_ + "/bad.err");
    for (const auto& s : c.says) EXPECT_NE(err.find(s), std::string::npos) << line << "-> " << err;
    EXPECT_NE(err.find("rangesift_delay_line: "), std::string::npos) << line << "-> " << err;
  }
}

}  // namespace
}  // namespace rangesift::test
