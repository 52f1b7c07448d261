#pragma once
// The bench's side of a transport row: pings out to an echo process, pongs in, the echo's running count; over any
// `Link` (dds::SegmentSample topics in transport.cpp, loaned fixed-size samples in loaned.cpp) with
//   bool matched();                                     // both directions matched
//   void send(std::uint64_t id, std::uint32_t flags);   // one ping (the payload is the link's)
//   void take(std::vector<Pong>& out, Nanos timeout);   // the pongs that arrived, waiting up to `timeout` for one
//   std::size_t bytes() const;                          // payload bytes per ping
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "quantile.hpp"

namespace rangesift::bench {

inline constexpr Nanos kAnswerTimeoutNs = 1'000'000'000;  // a round trip unanswered this long is lost
inline constexpr Nanos kBurstQuietNs = 300'000'000;       // a burst is over when nothing came back for this long
// A burst's pings: counted by the echo, not answered (answers would contend with the burst for the same sockets and
// the bench's keep-last pong history, which nobody reads while the burst is written).
inline constexpr std::uint32_t kCountOnly = 1u << 31;

struct Pong {
  std::uint64_t id = 0;
  std::uint64_t count = 0;  // the echo's count of kCountOnly pings taken so far
};

// One of the kernel's UDP counters in this network namespace (/proc/net/snmp, "Udp:" lines), -1 if unreadable:
// RcvbufErrors (datagrams dropped for a full socket receive buffer), OutDatagrams (datagrams sent).
inline long long udp_counter(const char* counter) {
  std::ifstream snmp("/proc/net/snmp");
  std::string header, values;
  while (std::getline(snmp, header) && std::getline(snmp, values)) {
    if (header.rfind("Udp:", 0) != 0) continue;
    std::istringstream names(header), counts(values);
    std::string name, count;
    while (names >> name && counts >> count)
      if (name == counter) return std::stoll(count);
  }
  return -1;
}

struct Latency {
  double p50_ms = 0, p99_ms = 0;
  std::size_t n = 0, lost = 0;
  double datagrams = 0;  // UDP datagrams this namespace sent per round trip (ping + pong): ~0 when SHM carries them
};

struct Burst {
  int sent = 0;
  std::uint64_t took = 0;      // of the burst, by the echo's count
  double write_s = 0;          // writing the burst
  bool counted = false;        // the echo's count was read before and after
  long long rcvbuf_drops = 0;  // datagrams, all sockets of the namespace, from the burst's start to kBurstQuietNs after
};

template <class Link>
class Pinger {
 public:
  explicit Pinger(Link& link) : link_(link) {}

  bool matched(Nanos timeout_ns) {
    const Nanos until = monotonic_ns() + timeout_ns;
    while (monotonic_ns() < until) {
      if (link_.matched()) return true;
      usleep(20'000);
    }
    return false;
  }

  Latency round_trips(int n) {
    std::vector<Nanos> rtt;
    Latency l;
    const long long out_before = udp_counter("OutDatagrams");
    for (int i = 0; i < n; ++i) {
      const std::uint64_t id = ++id_;
      const Nanos t0 = monotonic_ns();
      link_.send(id, 0);
      bool back = false;
      for (Nanos now = t0; !back && now - t0 < kAnswerTimeoutNs; now = monotonic_ns()) {
        link_.take(got_, kAnswerTimeoutNs - (now - t0));
        for (const Pong& g : got_) {
          if (g.id != id) continue;
          back = true;
          echo_count_ = g.count;
        }
      }
      if (back) {
        rtt.push_back(monotonic_ns() - t0);
      } else {
        ++l.lost;
      }
    }
    l.n = rtt.size();
    l.datagrams = static_cast<double>(udp_counter("OutDatagrams") - out_before) / std::max(1, n);
    if (rtt.empty()) return l;
    std::sort(rtt.begin(), rtt.end());
    l.p50_ms = quantile_ms(rtt, 0.5);
    l.p99_ms = quantile_ms(rtt, 0.99);
    return l;
  }

  // `n` kCountOnly pings back to back as fast as the writes return; the echo's count read before and after (one
  // answered ping each, after kBurstQuietNs for the echo to drain its reader).
  Burst burst(int n) {
    Burst b;
    const bool before = count();
    const std::uint64_t took_before = echo_count_;
    const long long rcvbuf_before = udp_counter("RcvbufErrors");
    const Nanos t0 = monotonic_ns();
    for (; b.sent < n; ++b.sent) link_.send(++id_, kCountOnly);
    b.write_s = static_cast<double>(monotonic_ns() - t0) / 1e9;
    usleep(static_cast<useconds_t>(kBurstQuietNs / 1000));
    b.rcvbuf_drops = udp_counter("RcvbufErrors") - rcvbuf_before;
    b.counted = before && count();
    b.took = echo_count_ - took_before;
    return b;
  }

 private:
  Link& link_;
  std::vector<Pong> got_;
  std::uint64_t id_ = 0, echo_count_ = 0;

  // Reads the echo's count (into echo_count_) with an answered ping; a few tries, a ping may be lost too.
  bool count() {
    for (int attempt = 0; attempt < 3; ++attempt)
      if (round_trips(1).n == 1) return true;
    return false;
  }
};

inline void print_header() {
  std::printf("%-8s %8s %9s %9s %11s %5s %6s | %6s %9s %8s %9s %6s %7s %10s\n", "config", "bytes", "rt p50", "rt p99",
              "1-way p50", "lost", "dgr/rt", "burst", "written/s", "MB/s", "echo took", "drops", "drop %",
              "rcvbuf dgr");
}

// One row; false when a round trip or the burst's count got no answer at all.
inline bool print_row(const char* name, std::size_t bytes, const Latency& l, const Burst& b) {
  const double sent = b.sent;
  std::printf("%-8s %8zu %9.3f %9.3f %11.3f %5zu %6.1f | %6d %9.0f %8.1f %9llu %6.0f %7.1f %10lld\n", name, bytes,
              l.p50_ms, l.p99_ms, l.p50_ms / 2, l.lost, l.datagrams, b.sent, sent / b.write_s,
              sent * static_cast<double>(bytes) / b.write_s / 1e6, static_cast<unsigned long long>(b.took),
              sent - static_cast<double>(b.took), 100.0 * (sent - static_cast<double>(b.took)) / sent, b.rcvbuf_drops);
  return l.n > 0 && b.counted;
}

}  // namespace rangesift::bench
