#include "transport.hpp"

#include <unistd.h>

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
#include "forked.hpp"
#include "pinger.hpp"
#if RANGESIFT_BENCH_SHM
#include "loaned.hpp"
#endif

namespace rangesift::bench {
namespace {

constexpr const char* kPingTopic = "rt/rangesift_bench/ping";
constexpr const char* kPongTopic = "rt/rangesift_bench/pong";

// One Cyclone configuration under test; each on a domain of its own (Cyclone allows one configuration per domain id
// and process) and never the bench's worker domains (41, 42).
struct Transport {
  const char* name;
  config::DdsSection dds;
  bool shared_memory = false;  // the samples must not go over UDP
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

// The echo process: counts the kCountOnly pings it takes, writes every other ping back as a pong stamped with that
// count in frame_id; until told to stop (SIGTERM, also at its parent's end).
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
  for (const Nanos until = monotonic_ns() + kEchoLifetimeNs; monotonic_ns() < until && !stop_requested();) {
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

// The SegmentSample topics as a Pinger link: the sample's sid is the ping's id, the pong's frame_id the echo's count.
class SegmentLink {
 public:
  SegmentLink(dds::SegmentWriter ping, dds::SegmentReader pong) : ping_(std::move(ping)), pong_(std::move(pong)) {}
  bool matched() { return ping_.matched_readers() > 0 && pong_.matched_writers() > 0; }
  void send(std::uint64_t id, std::uint32_t flags) {
    sample_.sid = id;
    sample_.flags = flags;
    (void)ping_.publish(sample_);
  }
  void take(std::vector<Pong>& out, Nanos timeout) {
    out.clear();
    (void)pong_.take(got_, timeout);
    for (const auto& g : got_) out.push_back({g.sid, g.frame_id});
  }
  [[nodiscard]] std::size_t bytes() const { return sample_.pixels.size(); }
  dds::SegmentSample& sample() { return sample_; }  // the ping's payload

 private:
  dds::SegmentWriter ping_;
  dds::SegmentReader pong_;
  dds::SegmentSample sample_;
  std::vector<dds::SegmentSample> got_;
};

// What the kernel granted Cyclone's UDP sockets in this namespace (ss -m: rb = receive, tb = send buffer, bytes).
void print_socket_buffers() {
  std::fflush(stdout);
  (void)std::system(
      "printf '  sockets (count, ss -uam rb/tb bytes):'; ss -uanm | grep -o 'rb[0-9]*,t[0-9]*,tb[0-9]*' | "
      "sed 's/,t[0-9]*,/ /' | sort | uniq -c | tr -s ' ' | tr '\\n' ';'; echo");
}

// One configuration's rows (both sizes) against its echo, which is told to go here and stopped at the end.
bool run_config(const Transport& t, std::unique_ptr<Forked> echo, const TransportOptions& options) {
  if (!echo->ok() || !echo->go()) {
    std::fprintf(stderr, "bench_dds: cannot start the %s echo process\n", t.name);
    return false;
  }
  auto participant = dds::Participant::open(t.dds);
  if (!participant) {
    std::fprintf(stderr, "bench_dds: %s: %s\n", t.name, participant.error().message().c_str());
    return false;
  }
  auto ping = dds::SegmentWriter::open(*participant, kPingTopic);
  auto pong = dds::SegmentReader::open(*participant, kPongTopic);
  if (!ping || !pong) {
    std::fprintf(stderr, "bench_dds: %s\n", (!ping ? ping.error() : pong.error()).message().c_str());
    return false;
  }
  SegmentLink link(std::move(*ping), std::move(*pong));
  Pinger pinger(link);
  if (!pinger.matched(10'000'000'000)) {
    std::fprintf(stderr, "bench_dds: the %s echo did not match within 10 s\n", t.name);
    return false;
  }
  usleep(300'000);  // both directions' readers and writers matched on both sides
  bool ok = true;
  const std::vector<std::pair<int, int>> sizes = {{140, 112}, {480, 480}};  // our rescaled segment; the reference's
  for (const auto& [w, h] : sizes) {
    dds::SegmentSample& s = link.sample();
    s.width = static_cast<std::uint32_t>(w);
    s.height = static_cast<std::uint32_t>(h);
    s.box_w = w;
    s.box_h = h;
    s.pixels.resize(s.width * s.height);
    for (std::size_t i = 0; i < s.pixels.size(); ++i) s.pixels[i] = static_cast<std::uint8_t>(i * 31);
    (void)pinger.round_trips(20);  // warm-up
    const Latency l = pinger.round_trips(options.round_trips);
    const Burst b = pinger.burst(options.burst);
    ok = print_row(t.name, link.bytes(), l, b) && ok;
    if (t.shared_memory && l.datagrams >= 1) {
      std::fprintf(stderr, "bench_dds: %s: %.1f UDP datagrams per round trip: the samples did not go through RouDi\n",
                   t.name, l.datagrams);
      ok = false;
    }
  }
  print_socket_buffers();
  return ok;  // the echo's sockets go with it, before the next configuration's
}

#if RANGESIFT_BENCH_SHM
// The shared-memory rows, in a process of their own (Forked): the SegmentSample serialised into a chunk, then the
// loaned fixed-size sample.
int run_shm_rows(const TransportOptions& options) {
  // Cyclone 0.10 (Debian's is built with iceoryx) serialises a SegmentSample into a chunk: not a fixed-size type.
  const Transport shm{"shm", shared_memory_on_lo(45), true};
  const config::DdsSection loaned_dds = shared_memory_on_lo(loaned::kDomain);
  auto shm_echo = std::make_unique<Forked>([&shm] { return echo(shm.dds); });  // forked before any DDS entity
  auto loaned_echo = std::make_unique<Forked>([&loaned_dds] { return loaned::echo(loaned_dds); });
  bool ok = run_config(shm, std::move(shm_echo), options);
  ok = loaned::run_row(loaned_dds, *loaned_echo, options) && ok;
  std::fflush(stdout);
  return ok ? 0 : 1;
}
#endif

}  // namespace

int run_transport(const TransportOptions& options) {
  const std::vector<Transport> configs = transports();
  std::vector<std::unique_ptr<Forked>> echoes;  // all forked before any DDS entity exists here
  for (const auto& t : configs) echoes.push_back(std::make_unique<Forked>([&t] { return echo(t.dds); }));
  std::unique_ptr<Forked> shm_rows;
#if RANGESIFT_BENCH_SHM
  if (options.shm) shm_rows = std::make_unique<Forked>([&options] { return run_shm_rows(options); });
#endif
  std::printf(
      "transport: dds::SegmentSample ping-pong with an echo process, Cyclone DDS UDP on lo (private netns), no work "
      "in between; best-effort keep-last %d; round trips one in flight (%d), burst back to back (%d)\n",
      dds::kSegmentHistory, options.round_trips, options.burst);
  std::printf("reference (issue 12): 230 KB sample one-way ~0.3-0.4 ms median over UDP, ~0.16 ms over iceoryx SHM\n");
  print_header();
  int rc = 0;
  for (std::size_t c = 0; c < configs.size(); ++c) {
    if (!run_config(configs[c], std::move(echoes[c]), options)) rc = 1;
  }
  if (shm_rows) {
    std::fflush(stdout);
    if (!shm_rows->go() || shm_rows->wait() != 0) rc = 1;
  }
  std::printf(
      "config: Cyclone's default socket buffers, tuned ones, or its iceoryx shared memory (shm: the SegmentSample "
      "serialised into a chunk; shm-loan: a fixed-size sample loaned from the writer, rangesift_bench::Blob); "
      "rt: round trip ping + pong (ms); 1-way = rt / 2; dgr/rt: UDP datagrams sent per round trip; burst: pings "
      "written back to back, not answered; written/s, "
      "MB/s: the burst's dds_write rate; echo took: burst pings the echo process took from its reader; drops = burst - "
      "took (socket buffers and the reader's keep-last history); rcvbuf dgr: UDP datagrams the kernel dropped for a "
      "full receive buffer during the burst (/proc/net/snmp RcvbufErrors; a sample is several datagrams)\n");
  return rc;
}

}  // namespace rangesift::bench
