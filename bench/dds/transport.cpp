#include "transport.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "config/config.hpp"
#include "dds/participant.hpp"
#include "dds/segments.hpp"
#include "quantile.hpp"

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

// A burst's pings: counted by the echo, not answered (answers would contend with the burst for the same sockets and
// the bench's keep-last pong history, which nobody reads while the burst is written).
constexpr std::uint32_t kCountOnly = 1u << 31;

// The echo process: counts the kCountOnly pings it takes, writes every other ping back as a pong stamped with that
// count in frame_id; until SIGTERM (default action) or its parent's end.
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
  std::uint64_t counted = 0;
  for (const Nanos until = monotonic_ns() + kEchoLifetimeNs; monotonic_ns() < until;) {
    if (auto st = in->take(got, 100'000'000); !st) {
      std::fprintf(stderr, "bench_dds echo: %s\n", st.error().message().c_str());
      return 1;
    }
    for (auto& sample : got) {
      if ((sample.flags & kCountOnly) != 0) {
        ++counted;
        continue;
      }
      sample.frame_id = counted;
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

// The kernel's count of UDP datagrams dropped for a full socket receive buffer, in this network namespace
// (/proc/net/snmp, Udp: RcvbufErrors); -1 if unreadable.
long long udp_rcvbuf_errors() {
  std::ifstream snmp("/proc/net/snmp");
  std::string header, values;
  while (std::getline(snmp, header) && std::getline(snmp, values)) {
    if (header.rfind("Udp:", 0) != 0) continue;
    std::istringstream names(header), counts(values);
    std::string name, count;
    while (names >> name && counts >> count)
      if (name == "RcvbufErrors") return std::stoll(count);
  }
  return -1;
}

struct Latency {
  double p50_ms = 0, p99_ms = 0;
  std::size_t n = 0, lost = 0;
};

struct Burst {
  int sent = 0;
  std::uint64_t took = 0;      // of the burst, by the echo's count
  double write_s = 0;          // writing the burst
  bool counted = false;        // the echo's count was read before and after
  long long rcvbuf_drops = 0;  // datagrams, all sockets of the namespace, from the burst's start to kBurstQuietNs after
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
          if (g.sid != s.sid) continue;
          back = true;
          echo_count_ = g.frame_id;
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
    l.p50_ms = quantile_ms(rtt, 0.5);
    l.p99_ms = quantile_ms(rtt, 0.99);
    return l;
  }

  // `n` kCountOnly pings back to back as fast as dds_write returns; the echo's count read before and after (one
  // answered ping each, after kBurstQuietNs for the echo to drain its reader).
  Burst burst(dds::SegmentSample& s, int n) {
    Burst b;
    const bool before = count(s);
    const std::uint64_t took_before = echo_count_;
    const long long rcvbuf_before = udp_rcvbuf_errors();
    s.flags = kCountOnly;
    const Nanos t0 = monotonic_ns();
    for (; b.sent < n; ++b.sent) {
      s.sid = ++sid_;
      (void)ping_.publish(s);
    }
    b.write_s = static_cast<double>(monotonic_ns() - t0) / 1e9;
    s.flags = 0;
    usleep(static_cast<useconds_t>(kBurstQuietNs / 1000));
    b.rcvbuf_drops = udp_rcvbuf_errors() - rcvbuf_before;
    b.counted = before && count(s);
    b.took = echo_count_ - took_before;
    return b;
  }

 private:
  dds::SegmentWriter ping_;
  dds::SegmentReader pong_;
  std::vector<dds::SegmentSample> got_;
  std::uint64_t sid_ = 0, echo_count_ = 0;

  // Reads the echo's count (into echo_count_) with an answered ping; a few tries, a ping may be lost too.
  bool count(dds::SegmentSample& s) {
    for (int attempt = 0; attempt < 3; ++attempt)
      if (round_trips(s, 1).n == 1) return true;
    return false;
  }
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
  std::printf("%-8s %8s %9s %9s %11s %5s | %6s %9s %8s %9s %6s %7s %10s\n", "buffers", "bytes", "rt p50", "rt p99",
              "1-way p50", "lost", "burst", "written/s", "MB/s", "echo took", "drops", "drop %", "rcvbuf dgr");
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
      const double bytes = static_cast<double>(s.pixels.size()), sent = b.sent;
      std::printf("%-8s %8zu %9.3f %9.3f %11.3f %5zu | %6d %9.0f %8.1f %9llu %6.0f %7.1f %10lld\n", configs[c].name,
                  s.pixels.size(), l.p50_ms, l.p99_ms, l.p50_ms / 2, l.lost, b.sent, sent / b.write_s,
                  sent * bytes / b.write_s / 1e6, static_cast<unsigned long long>(b.took),
                  sent - static_cast<double>(b.took), 100.0 * (sent - static_cast<double>(b.took)) / sent,
                  b.rcvbuf_drops);
      if (l.n == 0 || !b.counted) rc = 1;
    }
    print_socket_buffers();
    echoes[c].reset();  // its sockets gone before the next configuration's
  }
  std::printf(
      "rt: round trip ping + pong (ms); 1-way = rt / 2; burst: pings written back to back, not answered; written/s, "
      "MB/s: the burst's dds_write rate; echo took: burst pings the echo process took from its reader; drops = burst - "
      "took (socket buffers and the reader's keep-last history); rcvbuf dgr: UDP datagrams the kernel dropped for a "
      "full receive buffer during the burst (/proc/net/snmp RcvbufErrors; a sample is several datagrams)\n");
  return rc;
}

}  // namespace rangesift::bench
