// bench_fuser: per-frame cost of fusion::Fuser::process (hold the two newest frames per stream, publish the pair with
// the smallest capture-time gap) under random arrival jitter, against the simplest pairing in the same run: "latest of
// each" (publish the newest colour and newest range frame once both streams have a fresh one). Reports p50/p99/max of
// the per-call cost (averaged over blocks of 32 calls, timer overhead subtracted), the cost ratio, and what the extra
// work buys: the distribution of the published pairs' gaps.
//   bench_fuser [--smoke] [--frames N] [--jitter-ms J]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "fusion/fuser.hpp"

namespace {

using rangesift::Nanos;
using rangesift::fusion::Stream;

struct Event {
  Stream stream;
  Nanos t_capture;  // the frame's capture timestamp (what the pair gap is computed from)
  Nanos t_arrival;  // when it reaches the fuser: capture + transport latency + jitter
};

// Two free-running cameras (the demo's rates: colour 15 fps, range 12 fps), independent clocks, Gaussian period
// jitter, random transport delay (so frames of the two streams interleave in every order) and 2 % lost frames.
std::vector<Event> make_events(std::size_t n, double jitter_ms, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> period_jitter(0.0, jitter_ms * 1e6);
  std::uniform_real_distribution<double> delay(0.0, 3.0 * jitter_ms * 1e6);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Event> ev;
  ev.reserve(n);
  const double period[2] = {1e9 / 15.0, 1e9 / 12.0};
  double t[2] = {0.0, 7e6};  // clock offset between the cameras
  while (ev.size() < n) {
    const int s = t[0] <= t[1] ? 0 : 1;
    t[s] += period[s] + period_jitter(rng);
    if (u(rng) < 0.02) continue;  // lost frame
    const auto cap = static_cast<Nanos>(t[s]);
    ev.push_back(Event{s == 0 ? Stream::colour : Stream::range, cap, cap + static_cast<Nanos>(5e6 + delay(rng))});
  }
  std::sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.t_arrival < b.t_arrival; });
  return ev;
}

// The reference: latest of each.
class LatestOfEach {
 public:
  struct Pair {
    std::uint64_t colour, range;
    Nanos gap_ns;
  };
  std::optional<Pair> process(Stream s, std::uint64_t frame, Nanos t) {
    Slot& slot = s == Stream::colour ? colour_ : range_;
    slot = Slot{frame, t, true, true};
    if (!colour_.fresh || !range_.fresh) return std::nullopt;
    colour_.fresh = range_.fresh = false;
    return Pair{colour_.frame, range_.frame, colour_.t > range_.t ? colour_.t - range_.t : range_.t - colour_.t};
  }

 private:
  struct Slot {
    std::uint64_t frame = 0;
    Nanos t = 0;
    bool valid = false, fresh = false;
  };
  Slot colour_, range_;
};

template <class T>
T pct(std::vector<T>& v, double p) {
  if (v.empty()) return T{};
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

struct Run {
  std::vector<double> cost;  // ns per call, averaged over each block of kBlock consecutive calls
  std::vector<Nanos> gaps;   // published pairs
  std::uint64_t published = 0;
  Nanos total_ns = 0;  // the whole event sequence, timed once (no per-block timer)
};

// A call costs a few nanoseconds, less than one clock read: calls are timed in blocks of kBlock consecutive events
// (two monotonic_ns() reads per block; their cost, measured alone, is subtracted) and each block's average per call
// is one sample of the distribution.
constexpr std::size_t kBlock = 32;

template <class Fuse>
Run run(const std::vector<Event>& ev, Fuse& fuse, Nanos overhead) {
  Run r;
  r.cost.reserve(ev.size() / kBlock + 1);
  r.gaps.reserve(ev.size());
  for (std::size_t b = 0; b + kBlock <= ev.size(); b += kBlock) {
    Nanos gaps[kBlock];
    bool got[kBlock];
    const Nanos t0 = rangesift::monotonic_ns();
    for (std::size_t i = 0; i < kBlock; ++i) {
      auto pair = fuse.process(ev[b + i].stream, static_cast<std::uint64_t>(b + i), ev[b + i].t_capture);
      got[i] = pair.has_value();
      gaps[i] = pair ? pair->gap_ns : 0;
    }
    const Nanos t1 = rangesift::monotonic_ns();
    r.cost.push_back(static_cast<double>(std::max<Nanos>(0, t1 - t0 - overhead)) / kBlock);
    for (std::size_t i = 0; i < kBlock; ++i) {
      if (!got[i]) continue;
      ++r.published;
      r.gaps.push_back(gaps[i]);
    }
  }
  return r;
}

template <class Make>
Nanos untimed_total(const std::vector<Event>& ev, Make make, std::uint64_t* sink) {
  auto fuse = make();
  const Nanos t0 = rangesift::monotonic_ns();
  for (std::size_t i = 0; i < ev.size(); ++i) {
    auto pair = fuse.process(ev[i].stream, static_cast<std::uint64_t>(i), ev[i].t_capture);
    if (pair) *sink += static_cast<std::uint64_t>(pair->gap_ns);
  }
  return rangesift::monotonic_ns() - t0;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t frames = 200000;
  double jitter_ms = 3;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--smoke") == 0) {
      frames = 2000;
    } else if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) {
      frames = std::strtoull(argv[++i], nullptr, 10);
    } else if (std::strcmp(argv[i], "--jitter-ms") == 0 && i + 1 < argc) {
      jitter_ms = std::strtod(argv[++i], nullptr);
    } else {
      std::fprintf(stderr, "usage: bench_fuser [--smoke] [--frames N] [--jitter-ms J]\n");
      return 2;
    }
  }
  if (frames < 10 || !(jitter_ms >= 0 && jitter_ms <= 100)) {
    std::fprintf(stderr, "bench_fuser: --frames must be >= 10 and --jitter-ms in 0..100\n");
    return 2;
  }
  const auto ev = make_events(frames, jitter_ms, 42);

  // Timer overhead: two back-to-back reads.
  std::vector<Nanos> empty;
  empty.reserve(frames);
  for (std::size_t i = 0; i < frames; ++i) {
    const Nanos t0 = rangesift::monotonic_ns();
    const Nanos t1 = rangesift::monotonic_ns();
    empty.push_back(t1 - t0);
  }
  const Nanos overhead = pct(empty, 0.5);

  rangesift::fusion::Fuser<std::uint64_t> fuser(rangesift::fusion::FuserOptions{});
  LatestOfEach latest;
  // Timed per call one after the other; the untimed loops alternate (fuser, reference, fuser, reference) and the
  // faster of each pair is kept, so a burst of machine load hits both alike.
  Run f = run(ev, fuser, overhead);
  Run l = run(ev, latest, overhead);
  std::uint64_t sink = 0;
  f.total_ns = untimed_total(
      ev, [] { return rangesift::fusion::Fuser<std::uint64_t>({}); }, &sink);
  l.total_ns = untimed_total(
      ev, [] { return LatestOfEach{}; }, &sink);
  const Nanos f_total2 = untimed_total(
      ev, [] { return rangesift::fusion::Fuser<std::uint64_t>({}); }, &sink);
  const Nanos l_total2 = untimed_total(
      ev, [] { return LatestOfEach{}; }, &sink);
  f.total_ns = std::min(f.total_ns, f_total2);
  l.total_ns = std::min(l.total_ns, l_total2);

  const auto& st = fuser.stats();
  if (st.colour_in != st.colour_paired + st.colour_unpaired + fuser.pending(Stream::colour) ||
      st.range_in != st.range_paired + st.range_unpaired + fuser.pending(Stream::range) ||
      st.published != f.published) {
    std::fprintf(stderr, "bench_fuser: fuser counters do not add up: %s\n", rangesift::fusion::to_string(st).c_str());
    return 1;
  }
  if (f.published == 0 || l.published == 0) {
    std::fprintf(stderr, "bench_fuser: nothing published\n");
    return 1;
  }

  std::printf(
      "bench_fuser: %zu frames (colour 15 fps + range 12 fps, period jitter sigma %.1f ms, delay 0..%.1f ms, "
      "2 %% lost); calls timed in blocks of %zu, timer overhead %lld ns subtracted per block\n\n",
      frames, jitter_ms, 3 * jitter_ms, kBlock, static_cast<long long>(overhead));
  std::printf(
      "| pairing | ns/call p50 | p99 | max | mean (untimed loop) | pairs | gap p50 ms | gap p99 ms "
      "| gap max ms |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  auto row = [&](const char* name, Run& r) {
    const double mean = static_cast<double>(r.total_ns) / static_cast<double>(frames);
    std::printf("| %s | %.1f | %.1f | %.1f | %.1f | %llu | %.2f | %.2f | %.2f |\n", name, pct(r.cost, 0.5),
                pct(r.cost, 0.99), pct(r.cost, 1.0), mean, static_cast<unsigned long long>(r.published),
                static_cast<double>(pct(r.gaps, 0.5)) / 1e6, static_cast<double>(pct(r.gaps, 0.99)) / 1e6,
                static_cast<double>(pct(r.gaps, 1.0)) / 1e6);
  };
  row("Fuser (smallest gap of 2x2 held)", f);
  row("latest of each (reference)", l);
  std::printf("\nratio Fuser / reference: p50 %.2f, p99 %.2f, mean %.2f; gap p99 %.2f\n",
              pct(f.cost, 0.5) / std::max(0.1, pct(l.cost, 0.5)), pct(f.cost, 0.99) / std::max(0.1, pct(l.cost, 0.99)),
              static_cast<double>(f.total_ns) / static_cast<double>(std::max<Nanos>(1, l.total_ns)),
              static_cast<double>(pct(f.gaps, 0.99)) / static_cast<double>(std::max<Nanos>(1, pct(l.gaps, 0.99))));
  std::printf("fuser stats: %s\n", rangesift::fusion::to_string(st).c_str());
  return sink == 0xdeadbeef ? 3 : 0;  // keeps the untimed loops' results alive
}
