#include "transport.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "config/config.hpp"
#include "dds/participant.hpp"
#include "dds/segments.hpp"

namespace rangesift::bench {
namespace {

constexpr const char* kPingTopic = "rt/rangesift_bench/ping";
constexpr const char* kPongTopic = "rt/rangesift_bench/pong";
constexpr Nanos kEchoLifetimeNs = 600'000'000'000;  // an echo outliving a crashed bench ends by itself
constexpr Nanos kAnswerTimeoutNs = 1'000'000'000;   // a round trip unanswered this long is lost
constexpr Nanos kBurstQuietNs = 300'000'000;        // a burst is over when nothing came back for this long

// One Cyclone configuration under test; each on a domain of its own (Cyclone allows one configuration per domain id
// and process) and never the bench's worker domains (41, 42).
struct Transport {
  const char* name;
  config::DdsSection dds;
};

std::vector<Transport> transports() {
  config::DdsSection base;
  base.interfaces = {"lo"};
  Transport by_default{"default", base};
  by_default.dds.domain_id = 43;
  // Cyclone 0.10's defaults: receive buffer 1 MiB requested, whatever is granted accepted; send buffer at least
  // 64 KiB. Tuned: larger minimums (participant creation fails if the kernel grants less). The kernel caps both at
  // net.core.rmem_max / wmem_max, which are not per network namespace (read-only inside ours).
  Transport tuned{"tuned", base};
  tuned.dds.domain_id = 44;
  tuned.dds.xml = dds::cyclone_xml(base);
  tuned.dds.xml.insert(tuned.dds.xml.rfind("</Domain>"),
                       "<Internal><SocketReceiveBufferSize min=\"8MiB\"/><SocketSendBufferSize min=\"2MiB\"/>"
                       "</Internal>");
  return {by_default, tuned};
}

// The echo process: takes pings, stamps frame_id with how many it has taken so far (the bench reads from it how many
// of a burst arrived), writes them back as pongs; until SIGTERM (default action) or its parent's end.
int echo(const config::DdsSection& s) {
  auto participant = dds::Participant::open(s);
  if (!participant) {
    std::fprintf(stderr, "bench_dds echo: %s\n", participant.error().message().c_str());
    return 1;
  }
  auto in = dds::SegmentReader::open(*participant, kPingTopic);
  auto out = dds::SegmentWriter::open(*participant, kPongTopic);
  if (!in || !out) {
    std::fprintf(stderr, "bench_dds echo: %s\n", (!in ? in.error() : out.error()).message().c_str());
    return 1;
  }
  std::vector<dds::SegmentSample> got;
  std::uint64_t taken = 0;
  for (const Nanos until = monotonic_ns() + kEchoLifetimeNs; monotonic_ns() < until;) {
    if (auto st = in->take(got, 100'000'000); !st) {
      std::fprintf(stderr, "bench_dds echo: %s\n", st.error().message().c_str());
      return 1;
    }
    for (auto& sample : got) {
      sample.frame_id = ++taken;
      (void)out->publish(sample);
    }
  }
  return 0;
}

// An echo forked now (no DDS entity or thread in this process yet) that opens its participant only when told
// (go()), so that only one configuration's sockets exist at a time; killed and reaped by the destructor.
class Echo {
 public:
  explicit Echo(const config::DdsSection& s) {
    int fds[2];
    if (pipe(fds) != 0) return;
    std::fflush(stdout);  // the child must not flush the parent's buffered output again
    pid_ = fork();
    if (pid_ == 0) {
      close(fds[1]);
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      char go = 0;
      const bool told = read(fds[0], &go, 1) == 1;
      _exit(told ? echo(s) : 0);
    }
    close(fds[0]);
    go_fd_ = fds[1];
  }
  Echo(const Echo&) = delete;
  Echo& operator=(const Echo&) = delete;
  ~Echo() {
    if (go_fd_ >= 0) close(go_fd_);  // an echo never told to go exits
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
  }
  [[nodiscard]] bool ok() const { return pid_ > 0 && go_fd_ >= 0; }
  bool go() const { return write(go_fd_, "g", 1) == 1; }

 private:
  pid_t pid_ = -1;
  int go_fd_ = -1;
};

struct Latency {
  double p50_ms = 0, p99_ms = 0;
  std::size_t n = 0, lost = 0;
};

struct Burst {
  int sent = 0;
  std::uint64_t echo_took = 0;  // at least: the last pongs of a burst may be the lost ones
  std::size_t back = 0;
  double write_s = 0, span_s = 0;  // writing the burst; first write to last pong
};

// The bench's side of one configuration: pings out, pongs in, the echo's running count.
class Pinger {
 public:
  Pinger(dds::SegmentWriter ping, dds::SegmentReader pong) : ping_(std::move(ping)), pong_(std::move(pong)) {}

  bool matched(Nanos timeout_ns) {
    const Nanos until = monotonic_ns() + timeout_ns;
    while (monotonic_ns() < until) {
      if (ping_.matched_readers() > 0 && pong_.matched_writers() > 0) return true;
      usleep(20'000);
    }
    return false;
  }

  Latency round_trips(dds::SegmentSample& s, int n) {
    std::vector<Nanos> rtt;
    Latency l;
    for (int i = 0; i < n; ++i) {
      s.sid = ++sid_;
      const Nanos t0 = monotonic_ns();
      (void)ping_.publish(s);
      bool back = false;
      for (Nanos now = t0; !back && now - t0 < kAnswerTimeoutNs; now = monotonic_ns()) {
        (void)pong_.take(got_, kAnswerTimeoutNs - (now - t0));
        for (const auto& g : got_) {
          echo_took_ = std::max(echo_took_, g.frame_id);
          back = back || g.sid == s.sid;
        }
      }
      if (back) {
        rtt.push_back(monotonic_ns() - t0);
      } else {
        ++l.lost;
      }
    }
    l.n = rtt.size();
    if (rtt.empty()) return l;
    std::sort(rtt.begin(), rtt.end());
    auto at = [&](double q) {
      return static_cast<double>(rtt[static_cast<std::size_t>(q * static_cast<double>(rtt.size() - 1))]) / 1e6;
    };
    l.p50_ms = at(0.5);
    l.p99_ms = at(0.99);
    return l;
  }

  // `n` pings back to back as fast as dds_write returns, then the pongs until kBurstQuietNs of silence.
  Burst burst(dds::SegmentSample& s, int n) {
    Burst b;
    const std::uint64_t first = sid_ + 1, took_before = echo_took_;
    const Nanos t0 = monotonic_ns();
    for (; b.sent < n; ++b.sent) {
      s.sid = ++sid_;
      (void)ping_.publish(s);
    }
    Nanos last = monotonic_ns();
    b.write_s = static_cast<double>(last - t0) / 1e9;
    for (Nanos quiet_since = last; monotonic_ns() - quiet_since < kBurstQuietNs;) {
      (void)pong_.take(got_, 50'000'000);
      for (const auto& g : got_) {
        echo_took_ = std::max(echo_took_, g.frame_id);
        if (g.sid >= first && g.sid <= sid_) ++b.back;
      }
      if (!got_.empty()) quiet_since = last = monotonic_ns();
    }
    b.echo_took = echo_took_ - took_before;
    b.span_s = static_cast<double>(last - t0) / 1e9;
    return b;
  }

 private:
  dds::SegmentWriter ping_;
  dds::SegmentReader pong_;
  std::vector<dds::SegmentSample> got_;
  std::uint64_t sid_ = 0, echo_took_ = 0;
};

// What the kernel granted Cyclone's UDP sockets in this namespace (ss -m: rb = receive, tb = send buffer, bytes).
void print_socket_buffers() {
  std::fflush(stdout);
  (void)std::system(
      "printf '  sockets (count, ss -uam rb/tb bytes):'; ss -uanm | grep -o 'rb[0-9]*,t[0-9]*,tb[0-9]*' | "
      "sed 's/,t[0-9]*,/ /' | sort | uniq -c | tr -s ' ' | tr '\\n' ';'; echo");
}

}  // namespace

int run_transport(const TransportOptions& options) {
  const std::vector<Transport> configs = transports();
  std::vector<std::unique_ptr<Echo>> echoes;  // all forked before any DDS entity exists here
  for (const auto& t : configs) echoes.push_back(std::make_unique<Echo>(t.dds));
  std::printf(
      "transport: dds::SegmentSample ping-pong with an echo process, Cyclone DDS UDP on lo (private netns), no work "
      "in between; best-effort keep-last %d; round trips one in flight (%d), burst back to back (%d)\n",
      dds::kSegmentHistory, options.round_trips, options.burst);
  std::printf("reference (issue 12): 230 KB sample one-way ~0.3-0.4 ms median over UDP, ~0.16 ms over iceoryx SHM\n");
  std::printf("%-8s %8s %9s %9s %11s %5s | %6s %9s %8s %9s %6s %6s %9s\n", "buffers", "bytes", "rt p50", "rt p99",
              "1-way p50", "lost", "burst", "written/s", "MB/s", "echo took", "back", "drops", "back/s");
  int rc = 0;
  const std::vector<std::pair<int, int>> sizes = {{140, 112}, {480, 480}};  // our rescaled segment; the reference's
  for (std::size_t c = 0; c < configs.size(); ++c) {
    if (!echoes[c]->ok() || !echoes[c]->go()) {
      std::fprintf(stderr, "bench_dds: cannot start the %s echo process\n", configs[c].name);
      return 1;
    }
    auto participant = dds::Participant::open(configs[c].dds);
    if (!participant) {
      std::fprintf(stderr, "bench_dds: %s buffers: %s\n", configs[c].name, participant.error().message().c_str());
      return 1;
    }
    auto ping = dds::SegmentWriter::open(*participant, kPingTopic);
    auto pong = dds::SegmentReader::open(*participant, kPongTopic);
    if (!ping || !pong) {
      std::fprintf(stderr, "bench_dds: %s\n", (!ping ? ping.error() : pong.error()).message().c_str());
      return 1;
    }
    Pinger pinger(std::move(*ping), std::move(*pong));
    if (!pinger.matched(10'000'000'000)) {
      std::fprintf(stderr, "bench_dds: the %s echo did not match within 10 s\n", configs[c].name);
      return 1;
    }
    usleep(300'000);  // both directions' readers and writers matched on both sides
    for (const auto& [w, h] : sizes) {
      dds::SegmentSample s;
      s.width = static_cast<std::uint32_t>(w);
      s.height = static_cast<std::uint32_t>(h);
      s.box_w = w;
      s.box_h = h;
      s.pixels.resize(s.width * s.height);
      for (std::size_t i = 0; i < s.pixels.size(); ++i) s.pixels[i] = static_cast<std::uint8_t>(i * 31);
      (void)pinger.round_trips(s, 20);  // warm-up
      const Latency l = pinger.round_trips(s, options.round_trips);
      const Burst b = pinger.burst(s, options.burst);
      const double bytes = static_cast<double>(s.pixels.size());
      std::printf("%-8s %8zu %9.3f %9.3f %11.3f %5zu | %6d %9.0f %8.1f %9llu %6zu %6zu %9.0f\n", configs[c].name,
                  s.pixels.size(), l.p50_ms, l.p99_ms, l.p50_ms / 2, l.lost, b.sent, b.sent / b.write_s,
                  b.sent * bytes / b.write_s / 1e6, static_cast<unsigned long long>(b.echo_took), b.back,
                  static_cast<std::size_t>(b.sent) - b.back, static_cast<double>(b.back) / b.span_s);
      if (l.n == 0 || b.back == 0) rc = 1;
    }
    print_socket_buffers();
    echoes[c].reset();  // its sockets gone before the next configuration's
  }
  std::printf(
      "rt: round trip ping + pong (ms); 1-way = rt / 2; written/s, MB/s: the burst's dds_write rate; echo took: pings "
      "the echo took (at least); back: pongs received; drops = burst - back (either direction)\n");
  return rc;
}

}  // namespace rangesift::bench
